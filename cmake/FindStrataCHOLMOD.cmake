# FindStrataCHOLMOD: SuiteSparse's CHOLMOD with the ordering libraries it ships (AMD, COLAMD, CAMD,
# CCOLAMD) and SuiteSparse_config, and the BLAS/LAPACK it runs on (the incremental smoother's
# dense clique kernels call them too). Defines the imported target StrataDeps::CHOLMOD.
# Debian installs the headers in /usr/include/suitesparse; scripts/setup.sh makes OpenBLAS
# (serial) the system's BLAS/LAPACK.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
foreach(lib amd colamd camd ccolamd suitesparseconfig)
  string(TOUPPER ${lib} LIB)
  find_library(SUITESPARSE_${LIB}_LIBRARY ${lib})
  list(APPEND _cholmod_deps SUITESPARSE_${LIB}_LIBRARY)
endforeach()

# Generic: -llapack -lblas, the libraries CHOLMOD itself links, resolved at run time through
# Debian's alternatives (ATLAS's own libraries, when installed too, would otherwise come first).
set(_strata_saved_bla_vendor "${BLA_VENDOR}")
set(BLA_VENDOR Generic)
find_package(LAPACK QUIET)
set(BLA_VENDOR "${_strata_saved_bla_vendor}")

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(StrataCHOLMOD REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR ${_cholmod_deps}
                                  LAPACK_LIBRARIES)

if(StrataCHOLMOD_FOUND AND NOT TARGET StrataDeps::CHOLMOD)
  add_library(StrataDeps::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(StrataDeps::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SUITESPARSE_AMD_LIBRARY};${SUITESPARSE_COLAMD_LIBRARY};${SUITESPARSE_CAMD_LIBRARY};${SUITESPARSE_CCOLAMD_LIBRARY};${SUITESPARSE_SUITESPARSECONFIG_LIBRARY};${LAPACK_LIBRARIES}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY ${_cholmod_deps})
