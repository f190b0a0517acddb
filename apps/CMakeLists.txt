add_subdirectory(exo)
