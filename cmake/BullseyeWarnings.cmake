# Warnings for project targets only; third-party headers come in as SYSTEM includes.
function(bullseye_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
                                           -Wnon-virtual-dtor -Wold-style-cast)
endfunction()
