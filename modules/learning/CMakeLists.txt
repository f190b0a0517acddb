# exo_learning: GPR dataset augmentation, latent maps (deep autoencoder, PCA, identity),
# PI²-CMA / PI^BB, the eq. (5) cycle cost and the versioned model file. Pure computation.
file(GLOB EXO_LEARNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT TARGET exo_primitives)
  # The demo -> DMP -> dataset step needs the rhythmic DMP; everything else builds without it.
  list(FILTER EXO_LEARNING_SOURCES EXCLUDE REGEX "(demo_dataset|train_pipeline)\\.cpp$")
endif()
add_library(exo_learning STATIC ${EXO_LEARNING_SOURCES})
target_include_directories(exo_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_learning PUBLIC exo_core Eigen3::Eigen exo_options)
if(TARGET exo_primitives)
  target_link_libraries(exo_learning PUBLIC exo_primitives exo_gait)
  target_compile_definitions(exo_learning PUBLIC EXO_LEARNING_HAVE_DMP=1)
endif()
