# CMake package of vp4d: find_package(vp4d CONFIG) gives vp4d::vp4d (shared)
# and vp4d::vp4d_static. Relocatable: paths are found from this file's place
# (PREFIX/lib/cmake/vp4d).
get_filename_component(_vp4d_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET vp4d::vp4d)
  add_library(vp4d::vp4d SHARED IMPORTED)
  set_target_properties(vp4d::vp4d PROPERTIES
    IMPORTED_LOCATION "${_vp4d_prefix}/lib/libvp4d.so"
    INTERFACE_INCLUDE_DIRECTORIES "${_vp4d_prefix}/include")
  add_library(vp4d::vp4d_static STATIC IMPORTED)
  set_target_properties(vp4d::vp4d_static PROPERTIES
    IMPORTED_LOCATION "${_vp4d_prefix}/lib/libvp4d.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_vp4d_prefix}/include"
    INTERFACE_LINK_LIBRARIES "pthread;dl;m")
endif()
unset(_vp4d_prefix)
