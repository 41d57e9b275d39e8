# Imported targets for the Debian packages. OMPL 1.5.2, orocos_kdl and urdfdom export variables,
# not targets; find_package(kdl_parser) drags in ROS, so kdl_parser is found as a plain library.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)                 # exports target `fcl`
find_package(ompl REQUIRED)                # OMPL_INCLUDE_DIRS, OMPL_LIBRARIES
find_package(orocos_kdl REQUIRED)          # orocos_kdl_INCLUDE_DIRS, orocos_kdl_LIBRARIES
find_package(urdfdom REQUIRED)             # urdfdom_INCLUDE_DIRS, urdfdom_LIBRARIES
find_package(Threads REQUIRED)
# assimp (Debian's libassimp-dev) reads the URDF collision meshes: STL, OBJ and COLLADA in one
# library, the reader MoveIt and RViz use (docs/meshes.md says why).
find_package(assimp REQUIRED)              # exports target assimp::assimp
find_library(SIMPNET_KDL_PARSER_LIBRARY NAMES kdl_parser REQUIRED)
find_path(SIMPNET_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
# TinyXML (v1), the parser urdfdom itself uses: the loader checks a URDF's link/joint graph on
# the raw XML before urdfdom and kdl_parser recurse over it.
find_library(SIMPNET_TINYXML_LIBRARY NAMES tinyxml REQUIRED)
find_path(SIMPNET_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)

if(NOT TARGET simpnet_deps::ompl)
  add_library(simpnet_deps::ompl INTERFACE IMPORTED)
  target_include_directories(simpnet_deps::ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(simpnet_deps::ompl INTERFACE ${OMPL_LIBRARIES})

  add_library(simpnet_deps::kdl INTERFACE IMPORTED)
  find_library(SIMPNET_OROCOS_KDL_LIBRARY NAMES orocos-kdl REQUIRED)
  target_include_directories(simpnet_deps::kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS}
                             ${SIMPNET_KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(simpnet_deps::kdl INTERFACE ${SIMPNET_KDL_PARSER_LIBRARY}
                        ${SIMPNET_OROCOS_KDL_LIBRARY})

  add_library(simpnet_deps::urdf INTERFACE IMPORTED)
  target_include_directories(simpnet_deps::urdf SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS}
                             ${SIMPNET_TINYXML_INCLUDE_DIR})
  target_link_libraries(simpnet_deps::urdf INTERFACE ${urdfdom_LIBRARIES} ${SIMPNET_TINYXML_LIBRARY})
endif()
