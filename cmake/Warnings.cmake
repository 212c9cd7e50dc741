# Project warning flags, applied per target with janssen_warnings(<target>).
function(janssen_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endfunction()
