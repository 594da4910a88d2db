# Debian's libgiftiio-dev ships no CMake package; find it by header and library.
find_path(GIFTI_INCLUDE_DIR gifti_io.h PATH_SUFFIXES gifti)
find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti)
find_library(GIFTI_LIBRARY giftiio)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(GIFTI REQUIRED_VARS GIFTI_LIBRARY GIFTI_INCLUDE_DIR NIFTI_INCLUDE_DIR)
if(GIFTI_FOUND AND NOT TARGET GIFTI::GIFTI)
    add_library(GIFTI::GIFTI UNKNOWN IMPORTED)
    set_target_properties(GIFTI::GIFTI PROPERTIES
        IMPORTED_LOCATION "${GIFTI_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${GIFTI_INCLUDE_DIR};${NIFTI_INCLUDE_DIR}")
endif()
mark_as_advanced(GIFTI_INCLUDE_DIR NIFTI_INCLUDE_DIR GIFTI_LIBRARY)
