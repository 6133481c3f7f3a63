# libcsv (Debian's libcsv-dev), the CSV parser of the tool's readers (apps/io/csv.cpp). It ships
# no CMake or pkg-config file: this finds its header and library and gives the target
# Libcsv::csv.
find_path(Libcsv_INCLUDE_DIR NAMES csv.h)
find_library(Libcsv_LIBRARY NAMES csv)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Libcsv REQUIRED_VARS Libcsv_LIBRARY Libcsv_INCLUDE_DIR)
if(Libcsv_FOUND AND NOT TARGET Libcsv::csv)
  add_library(Libcsv::csv UNKNOWN IMPORTED)
  set_target_properties(Libcsv::csv PROPERTIES IMPORTED_LOCATION "${Libcsv_LIBRARY}"
                                               INTERFACE_INCLUDE_DIRECTORIES
                                               "${Libcsv_INCLUDE_DIR}")
endif()
mark_as_advanced(Libcsv_INCLUDE_DIR Libcsv_LIBRARY)
