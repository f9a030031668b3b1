# Helpers for moth's own build. Not installed.

# moth_optional_dependency(<VAR> <Package> [find_package args...])
# Defines option MOTH_WITH_<VAR>: AUTO (default) enables it when the package is found;
# ON requires the package; OFF skips it.
macro(moth_optional_dependency var package)
  set(MOTH_WITH_${var} AUTO CACHE STRING "Build the ${package} adapter (AUTO, ON, OFF)")
  set_property(CACHE MOTH_WITH_${var} PROPERTY STRINGS AUTO ON OFF)
  if(MOTH_WITH_${var} STREQUAL "OFF")
    set(MOTH_WITH_${var} OFF)
  elseif(MOTH_WITH_${var} STREQUAL "AUTO")
    find_package(${package} ${ARGN} QUIET)
    if(${package}_FOUND)
      set(MOTH_WITH_${var} ON)
    else()
      set(MOTH_WITH_${var} OFF)
    endif()
  else()
    find_package(${package} ${ARGN} REQUIRED)
    set(MOTH_WITH_${var} ON)
  endif()
endmacro()

# Warnings for moth's own compiled targets (never put on INTERFACE targets users link).
function(moth_set_warnings target)
  # -Wmaybe-uninitialized is off: GCC 12 reports copies of disengaged std::optional<Eigen-based
  # value> (Detection::box) as uninitialised reads depending on inlining; the sanitizer build
  # and valgrind check real uninitialised reads instead.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  if(MOTH_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
