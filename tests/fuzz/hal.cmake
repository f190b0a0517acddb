# CAN frame decoder and socketcand parser fuzzers (hal/). Each checks invariants, not only crashes:
#  fuzz_hal_pdo         pdo_decode with a fuzzed mapping; decode ok <=> length matches, and
#                       encode(decode(f)) == f
#  fuzz_hal_emcy        decode_emcy; encode(decode(f)) == f, every code has a name
#  fuzz_hal_sdo         SdoClient fed fuzzed server responses during upload/download transfers
#  fuzz_hal_cia402      statusword decode + the CiA 402 master walker: never commands
#                       "enable operation" unless asked to and the drive is switched on
#  fuzz_hal_socketcand  socketcand stream splitter + message parser + format round trip
foreach(t pdo emcy sdo cia402 socketcand)
  exo_add_fuzzer(fuzz_hal_${t} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_hal_${t}.cpp LIBS exo_hal)
endforeach()
