# compass_warnings(target): the warning set every own target builds with. Warnings are errors only
# when COMPASS_WERROR is on (the project's CI turns it on): a newer compiler's new warnings must not
# break anyone else's build.
option(COMPASS_WERROR "Treat compiler warnings as errors (the project's CI sets this)" OFF)
function(compass_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${COMPASS_WERROR}>:-Werror>)
endfunction()
