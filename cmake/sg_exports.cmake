# cmake -P sg_exports.cmake: writes the version script of a shared sg library
# from the public headers, so that it exports exactly the functions they
# declare (see sg_library.cmake for why a script and not -fvisibility).
#
#   -DCC=<compiler> -DINCLUDE=<lib/include> -DOUT=<file> -DNODE=<version node>
#   [-DSKIP=<name.h>]     a header of INCLUDE/sg/ whose functions are not exported
#
# The headers go through the compiler's preprocessor first: comments (which
# name internal calls) and macros are gone, and only text that came from
# INCLUDE/sg/ is read.  A name is exported when `sg_name (` appears in it:
# function pointers (`(*sg_cb)(`: a `)` between) and types do not match.
foreach(v CC INCLUDE OUT NODE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "sg_exports.cmake: -D${v}= missing")
  endif()
endforeach()

file(GLOB HEADERS ${INCLUDE}/sg/*.h)
if(SKIP)
  list(FILTER HEADERS EXCLUDE REGEX "/${SKIP}$")
endif()
set(names "")
foreach(h IN LISTS HEADERS)
  execute_process(COMMAND ${CC} -E -I${INCLUDE} ${h}
                  OUTPUT_VARIABLE text RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "sg_exports.cmake: preprocessing ${h} failed: ${err}")
  endif()
  # Keep the lines that came from this header (line markers: # N "file").
  string(REPLACE ";" "," text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(keep OFF)
  set(decl "")
  get_filename_component(hname "${h}" NAME)
  foreach(l IN LISTS lines)
    if(l MATCHES "^# [0-9]+ \"([^\"]*)\"")
      get_filename_component(f "${CMAKE_MATCH_1}" NAME)
      if(f STREQUAL hname)
        set(keep ON)
      else()
        set(keep OFF)
      endif()
    elseif(keep)
      string(APPEND decl " ${l}")
    endif()
  endforeach()
  string(REGEX MATCHALL "[^A-Za-z0-9_]sg_[A-Za-z0-9_]*[ \t]*\\(" calls "${decl}")
  foreach(c IN LISTS calls)
    string(REGEX REPLACE "^.(sg_[A-Za-z0-9_]*).*$" "\\1" c "${c}")
    list(APPEND names ${c})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES names)
list(SORT names)
if(NOT names)
  message(FATAL_ERROR "sg_exports.cmake: no function found in ${HEADERS}")
endif()

set(script "/* Generated from the public headers by cmake/sg_exports.cmake. */\n${NODE} {\nglobal:\n")
foreach(n IN LISTS names)
  string(APPEND script "\t${n};\n")
endforeach()
string(APPEND script "local:\n\t*;\n};\n")
# Rewritten only when it changes, so that the libraries relink only then.
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL script)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${script}")
