# libnifti2 (Debian libnifti2-dev) reads NIfTI-1 and NIfTI-2. Its shipped CMake package points at
# /usr/lib instead of the multiarch folder, so it is found here by header and library instead.
#
# libnifti2 and libniftiio (which libgiftiio needs) export functions of the same names with
# different structs (nifti_image_read, nifti_image_load, ... 98 names in 3.0.1). Linking
# libnifti2 directly and libniftiio only through libgiftiio puts libnifti2 first in the global
# lookup scope (the executable's NEEDED entries come before their own dependencies), so our calls
# bind to it; the one symbol libgiftiio takes from libniftiio (nifti_datatype_to_string) means
# the same in both. NiftiSymbolsTest in tests/io/test_volume_io.cpp pins it: it reads NIfTI-1,
# NIfTI-2 and GIfTI in one process and, with libnifti2 shared, checks where the nifti_* names
# resolve.
#
# That order is fragile: with libniftiio loaded first (linked directly ahead of libnifti2, or
# LD_PRELOADed), our calls reach libniftiio with libnifti2's structs and the heap is corrupted
# (test_io aborts in malloc). So by default libnifti2.a and libznz.a (PIC in Debian's -dev
# packages) are linked instead: cald's calls are then bound at link time to the copies inside
# the executable, whatever is loaded later (test_io passes with libniftiio preloaded), and
# --exclude-libs keeps those copies out of the dynamic symbol table of any shared library that
# embeds them (it has no effect on executables). Where the archives are missing, the shared
# libraries are used, with the lookup order above.
option(CALD_NIFTI2_STATIC "Link libnifti2 and libznz statically (immune to the libniftiio clash)"
    ON)

find_path(NIFTI2_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti)
if(CALD_NIFTI2_STATIC)
    find_library(NIFTI2_STATIC_LIBRARY NAMES libnifti2.a)
    find_library(NIFTI2_ZNZ_STATIC_LIBRARY NAMES libznz.a)
    mark_as_advanced(NIFTI2_STATIC_LIBRARY NIFTI2_ZNZ_STATIC_LIBRARY)
endif()
if(CALD_NIFTI2_STATIC AND NIFTI2_STATIC_LIBRARY AND NIFTI2_ZNZ_STATIC_LIBRARY)
    set(NIFTI2_LIBRARY "${NIFTI2_STATIC_LIBRARY}")
    set(NIFTI2_ZNZ_LIBRARY "${NIFTI2_ZNZ_STATIC_LIBRARY}")
    set(NIFTI2_LINKED_STATICALLY TRUE)
else()
    if(CALD_NIFTI2_STATIC AND NOT NIFTI2_FIND_QUIETLY)
        message(STATUS "libnifti2.a or libznz.a not found: linking libnifti2 as a shared library")
    endif()
    # A cache from an older configuration may hold the archives; look again for the shared ones.
    foreach(variable NIFTI2_LIBRARY NIFTI2_ZNZ_LIBRARY)
        if(${variable} MATCHES "\\.a$")
            unset(${variable} CACHE)
        endif()
    endforeach()
    find_library(NIFTI2_LIBRARY nifti2)
    find_library(NIFTI2_ZNZ_LIBRARY znz)
    set(NIFTI2_LINKED_STATICALLY FALSE)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(NIFTI2 REQUIRED_VARS NIFTI2_LIBRARY NIFTI2_ZNZ_LIBRARY
    NIFTI2_INCLUDE_DIR)
if(NIFTI2_FOUND AND NOT TARGET NIFTI2::NIFTI2)
    add_library(NIFTI2::NIFTI2 UNKNOWN IMPORTED)
    set_target_properties(NIFTI2::NIFTI2 PROPERTIES
        IMPORTED_LOCATION "${NIFTI2_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${NIFTI2_INCLUDE_DIR}"
        INTERFACE_LINK_LIBRARIES "${NIFTI2_ZNZ_LIBRARY};ZLIB::ZLIB;m")
    if(NIFTI2_LINKED_STATICALLY)
        set_target_properties(NIFTI2::NIFTI2 PROPERTIES
            INTERFACE_LINK_OPTIONS "LINKER:--exclude-libs,libnifti2.a:libznz.a")
    endif()
endif()
mark_as_advanced(NIFTI2_INCLUDE_DIR NIFTI2_LIBRARY NIFTI2_ZNZ_LIBRARY)
