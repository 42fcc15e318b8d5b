# Run at every build (cmake -P): writes OUT, a header naming the commit being
# compiled and whether tracked files differed from it, so a result names the
# code that produced it rather than whatever HEAD is when it runs. OUT is
# rewritten only when that changes, so an unchanged tree recompiles nothing.
#   -DSOURCE_DIR=... -DOUT=.../build_info.h
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD
                OUTPUT_VARIABLE commit RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rc EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT changes STREQUAL "")
    string(APPEND commit "-dirty")
  endif()
endif()
file(WRITE "${OUT}.new" "// Written by harness/build_info.cmake at build time.\n#define RAYBENCH_COMMIT \"${commit}\"\n")
file(COPY_FILE "${OUT}.new" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.new")
