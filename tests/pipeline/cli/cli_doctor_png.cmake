# `bullseye doctor` succeeds only when it says headless rendering works, and writes a
# real PNG of the size asked for (its header, not just a file).
# -DBULLSEYE=path -DOUT=file.png
file(REMOVE "${OUT}")
execute_process(COMMAND "${CMAKE_COMMAND}" -E env --unset=DISPLAY "${BULLSEYE}" doctor
                        --out "${OUT}" --size 200
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "exit code ${code}\nstdout: ${out}\nstderr: ${err}")
endif()
string(FIND "${out}" "headless rendering works" said)
if(said EQUAL -1)
  message(FATAL_ERROR "doctor did not say rendering works:\n${out}")
endif()
if(NOT EXISTS "${OUT}")
  message(FATAL_ERROR "no PNG at ${OUT}")
endif()
# Signature (8 bytes), IHDR length and type (8), width and height (8): bytes 0-23.
file(READ "${OUT}" head LIMIT 24 HEX)
if(NOT head STREQUAL "89504e470d0a1a0a0000000d49484452000000c8000000c8")
  message(FATAL_ERROR "${OUT} is not a 200x200 PNG (first bytes ${head})")
endif()
