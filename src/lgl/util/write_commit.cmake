# Writes OUT (a header defining LGL_GIT_COMMIT) from the git checkout at SRC, on every build, but touches it
# only when the commit changed, so that only version.cpp recompiles, and only then. "+dirty" marks a build of
# a tree with uncommitted changes to tracked files; "unknown" outside a git checkout of SRC itself (a source
# tarball unpacked inside another repository must not take that one's commit).
set(commit unknown)
execute_process(COMMAND git rev-parse --show-toplevel WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE top OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(rc EQUAL 0 AND NOT top STREQUAL "")
  file(REAL_PATH "${top}" top_real)
  file(REAL_PATH "${SRC}" src_real)
  if(top_real STREQUAL src_real)
    execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
                    OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
    if(rc EQUAL 0 AND NOT head STREQUAL "")
      set(commit "${head}")
      # --no-optional-locks: a build must not take .git/index.lock from a commit running beside it
      execute_process(COMMAND git --no-optional-locks status --porcelain --untracked-files=no
                      WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(NOT changes STREQUAL "")
        string(APPEND commit "+dirty")
      endif()
    endif()
  endif()
endif()
set(text "#define LGL_GIT_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
