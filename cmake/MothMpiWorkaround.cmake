# Debian 12's VTK 9.1 config (loaded by PCL's config) declares VTK::mpi with a link dependency on
# MPI::MPI_C but never finds MPI, which makes CMake's generate step fail for any project that
# finds PCL. moth's PCL components never link VTK; this defines MPI::MPI_C first: from FindMPI
# when C is enabled and MPI is installed, else as an empty stand-in (FindMPI, run later by a
# user, keeps an existing target). Installed with moth's package config.
if(NOT TARGET MPI::MPI_C)
  get_property(_moth_languages GLOBAL PROPERTY ENABLED_LANGUAGES)
  if("C" IN_LIST _moth_languages)
    find_package(MPI QUIET COMPONENTS C)
  endif()
  if(NOT TARGET MPI::MPI_C)
    add_library(MPI::MPI_C INTERFACE IMPORTED)
  endif()
  unset(_moth_languages)
endif()
