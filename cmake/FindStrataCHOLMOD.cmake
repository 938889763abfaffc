# FindStrataCHOLMOD: SuiteSparse's CHOLMOD with the ordering libraries it ships (AMD, COLAMD, CAMD,
# CCOLAMD) and SuiteSparse_config. Defines the imported target StrataDeps::CHOLMOD.
# Debian installs the headers in /usr/include/suitesparse.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
foreach(lib amd colamd camd ccolamd suitesparseconfig)
  string(TOUPPER ${lib} LIB)
  find_library(SUITESPARSE_${LIB}_LIBRARY ${lib})
  list(APPEND _cholmod_deps SUITESPARSE_${LIB}_LIBRARY)
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(StrataCHOLMOD REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR ${_cholmod_deps})

if(StrataCHOLMOD_FOUND AND NOT TARGET StrataDeps::CHOLMOD)
  add_library(StrataDeps::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(StrataDeps::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SUITESPARSE_AMD_LIBRARY};${SUITESPARSE_COLAMD_LIBRARY};${SUITESPARSE_CAMD_LIBRARY};${SUITESPARSE_CCOLAMD_LIBRARY};${SUITESPARSE_SUITESPARSECONFIG_LIBRARY}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY ${_cholmod_deps})
