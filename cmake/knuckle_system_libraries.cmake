# MuJoCo, OSMesa and NLopt as the imported targets knuckle::mujoco, knuckle::osmesa and
# knuckle::nlopt, found by path.
#
# Included twice: by the project's CMakeLists.txt, and by the installed knuckleConfig.cmake. The
# exported knuckle::sim and knuckle::render name these targets instead of the build machine's
# absolute library paths, and a consumer's find_package(knuckle) recreates them with find_library
# on its own machine, so an install prefix can be copied to another machine that has the two
# libraries somewhere else.
#
# Why not Debian's mujocoConfig.cmake: in 2.2.2-3 it lists /usr/include/libqhull_r/ among its
# include folders without depending on the package that provides it, so CMake refuses its
# imported target on a machine without libqhull-dev. The library and its headers are all we need.
#
# NLopt (libnlopt-cxx-dev, the design study's optimiser): Debian ships two CMake configurations
# with the same package name (nlopt and nlopt_cxx), so which one find_package(NLopt) takes depends
# on the search order; the C++ library and its header by path are unambiguous.
#
# Sets knuckle_SYSTEM_LIBRARIES_MISSING to the variables not found (empty when all are there);
# the includer decides whether that is fatal.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
find_library(OSMESA_LIBRARY OSMesa)
find_path(NLOPT_INCLUDE_DIR nlopt.hpp)
find_library(NLOPT_LIBRARY nlopt_cxx)
set(knuckle_SYSTEM_LIBRARIES_MISSING "")
foreach(v MUJOCO_INCLUDE_DIR MUJOCO_LIBRARY OSMESA_LIBRARY NLOPT_INCLUDE_DIR NLOPT_LIBRARY)
  if(NOT ${v})
    list(APPEND knuckle_SYSTEM_LIBRARIES_MISSING ${v})
  endif()
endforeach()
if(NOT knuckle_SYSTEM_LIBRARIES_MISSING)
  if(NOT TARGET knuckle::mujoco)
    add_library(knuckle::mujoco UNKNOWN IMPORTED)
    # An imported target's include folders are SYSTEM folders for whoever links it.
    set_target_properties(knuckle::mujoco PROPERTIES IMPORTED_LOCATION "${MUJOCO_LIBRARY}"
                                                     INTERFACE_INCLUDE_DIRECTORIES "${MUJOCO_INCLUDE_DIR}")
  endif()
  if(NOT TARGET knuckle::osmesa)
    add_library(knuckle::osmesa UNKNOWN IMPORTED)
    set_target_properties(knuckle::osmesa PROPERTIES IMPORTED_LOCATION "${OSMESA_LIBRARY}")
  endif()
  if(NOT TARGET knuckle::nlopt)
    add_library(knuckle::nlopt UNKNOWN IMPORTED)
    set_target_properties(knuckle::nlopt PROPERTIES IMPORTED_LOCATION "${NLOPT_LIBRARY}"
                                                    INTERFACE_INCLUDE_DIRECTORIES "${NLOPT_INCLUDE_DIR}")
  endif()
endif()
