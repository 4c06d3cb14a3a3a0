# Makes the installed copy of a module's public header:
#   cmake -DIN=core/core.h -DOUT=include/sylva/core.h -P public_header.cmake
# The installed headers sit side by side in include/sylva/, so
# #include "terrain/terrain.h" becomes #include "terrain.h"; and the
# declarations get C linkage for C++ programs (system headers stay outside).
set(modules core terrain wind vegetation scene render)
file(READ "${IN}" text)
get_filename_component(name "${IN}" NAME)

list(JOIN modules "|" alt)
string(REGEX REPLACE "#include \"(${alt})/(${alt})\\.h\"" "#include \"\\2.h\"" text "${text}")
string(REGEX MATCHALL "#include \"[^\"]*\"" quoted "${text}")
foreach(inc IN LISTS quoted)
  if(NOT inc MATCHES "^#include \"(${alt})\\.h\"$")
    message(FATAL_ERROR "${IN}: ${inc}: a public header may include only the other modules' "
                        "public headers (\"module/module.h\") and system headers")
  endif()
endforeach()

# extern "C" from after the last #include to before the guard's #endif.
string(FIND "${text}" "\n#include " last_include REVERSE)
if(last_include LESS 0)
  string(REGEX MATCH "#ifndef [A-Z0-9_]+\n#define [A-Z0-9_]+\n" guard "${text}")
  if(NOT guard)
    message(FATAL_ERROR "${IN}: no include guard")
  endif()
  string(FIND "${text}" "${guard}" at)
  string(LENGTH "${guard}" n)
  math(EXPR open_at "${at} + ${n} - 1")
else()
  math(EXPR from "${last_include} + 1")
  string(SUBSTRING "${text}" ${from} -1 rest)
  string(FIND "${rest}" "\n" eol)
  math(EXPR open_at "${from} + ${eol}")
endif()
string(FIND "${text}" "\n#endif" close_at REVERSE)
if(close_at LESS open_at)
  message(FATAL_ERROR "${IN}: no #endif closing the include guard")
endif()
math(EXPR mid_len "${close_at} - ${open_at}")
string(SUBSTRING "${text}" 0 ${open_at} head)
string(SUBSTRING "${text}" ${open_at} ${mid_len} body)
string(SUBSTRING "${text}" ${close_at} -1 tail)

string(STRIP "${body}" body)
file(WRITE "${OUT}.tmp"
  "/* Installed copy of ${name} (made by cmake/public_header.cmake); include <sylva/sylva.h>. */\n"
  "${head}\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
  "${body}\n\n#ifdef __cplusplus\n}\n#endif\n"
  "${tail}")
file(RENAME "${OUT}.tmp" "${OUT}")
