# The ROS 1 shell around ddpnav (docs/ROS.md): ddpnav_node, ddpnav_sim_node and their tests. Built
# only when pkg-config finds ROS 1 (Debian's ros-* packages), so the core builds and tests anywhere.
# No catkin: its CMake config files pull in catkin_pkg and write a devel/ tree; pkg-config has no
# side effects.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROS1 QUIET IMPORTED_TARGET roscpp actionlib move_base_msgs sensor_msgs nav_msgs geometry_msgs
                  visualization_msgs rosgraph_msgs std_msgs diagnostic_msgs tf2_ros)
if(NOT ROS1_FOUND)
  message(STATUS "ROS 1 not found by pkg-config: ros/ (ddpnav_node, ddpnav_sim_node) is not built")
  return()
endif()
message(STATUS "ROS 1 found (roscpp ${ROS1_roscpp_VERSION}): building ros/")

# Debian's generated ROS 1 message headers (and ros/serialization.h) spell allocator rebinding as
# `ContainerAllocator::template rebind<T>::other`, which C++20 removed from std::allocator. Rather
# than compile the glue as C++17 (our headers are C++20), corrected copies of exactly those headers
# go into the build folder, ahead of /usr/include: the same types, rebinding through
# std::allocator_traits. Quoted includes of a sibling become <dir/name> so they still resolve.
set(ros_fix_dir ${CMAKE_BINARY_DIR}/ros_cxx20_include)
file(WRITE ${ros_fix_dir}/ddpnav_ros_allocator_compat.h
     "#pragma once\n#include <memory>\nnamespace ddpnav_ros_compat {\n"
     "template <class A> struct rebinder {\n"
     "  template <class U> struct rebind { using other = typename std::allocator_traits<A>::template rebind_alloc<U>; };\n"
     "};\n}  // namespace ddpnav_ros_compat\n")
set(ros_fixed 0)
find_path(ros_includedir ros/ros.h HINTS ${ROS1_INCLUDE_DIRS})  # pkg-config drops /usr/include
list(APPEND ROS1_INCLUDE_DIRS ${ros_includedir})
list(REMOVE_DUPLICATES ROS1_INCLUDE_DIRS)
foreach(include_dir IN LISTS ROS1_INCLUDE_DIRS)
  file(GLOB candidates ${include_dir}/ros/*.h ${include_dir}/*_msgs/*.h)
  foreach(header IN LISTS candidates)
    file(READ ${header} text)
    string(FIND "${text}" "ContainerAllocator::template rebind<" at)
    if(at EQUAL -1)
      continue()
    endif()
    file(RELATIVE_PATH rel ${include_dir} ${header})
    get_filename_component(rel_dir ${rel} DIRECTORY)
    string(REPLACE "ContainerAllocator::template rebind<" "::ddpnav_ros_compat::rebinder<ContainerAllocator>::template rebind<"
           text "${text}")
    string(REGEX REPLACE "#include \"([A-Za-z0-9_]+\\.h)\"" "#include <${rel_dir}/\\1>" text "${text}")
    file(WRITE ${ros_fix_dir}/${rel} "#include <ddpnav_ros_allocator_compat.h>\n${text}")
    math(EXPR ros_fixed "${ros_fixed} + 1")
  endforeach()
endforeach()
message(STATUS "ROS 1 headers corrected for C++20: ${ros_fixed} (in ${ros_fix_dir})")

# The shell's own code (conversions, parameters, the controller core) as one library, so the node,
# the simulator node, the tests and the benchmark share it.
add_library(ddpnav_ros STATIC src/conversions.cpp src/parameters.cpp src/controller_core.cpp)
target_include_directories(ddpnav_ros SYSTEM BEFORE PUBLIC ${ros_fix_dir})
target_include_directories(ddpnav_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ddpnav_ros PUBLIC ddpnav_navigation PkgConfig::ROS1)

# Executables go where roslaunch/rostest look for package "ddpnav": the build folder's ros/ tree,
# which also gets package.xml (scripts/ros_env.sh puts it on ROS_PACKAGE_PATH).
set(ros_package_dir ${CMAKE_BINARY_DIR}/ros_package/ddpnav)
configure_file(package.xml ${ros_package_dir}/package.xml COPYONLY)
file(GLOB ros_package_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} launch/*.launch test/*.test scripts/*.py
     rviz/*.rviz)
foreach(f IN LISTS ros_package_files)
  configure_file(${f} ${ros_package_dir}/${f} COPYONLY)  # keeps the client's executable bit
endforeach()
add_executable(ddpnav_node src/ddpnav_node.cpp)
target_link_libraries(ddpnav_node PRIVATE ddpnav_ros)
add_executable(ddpnav_sim_node src/ddpnav_sim_node.cpp)
target_link_libraries(ddpnav_sim_node PRIVATE ddpnav_ros ddpnav_bench)
target_compile_definitions(ddpnav_sim_node PRIVATE DDPNAV_BARN_DIR="${DDPNAV_BARN_DIR}")
add_executable(ddpnav_ros_graph_test test/graph_test.cpp test/node_replica.cpp)
target_link_libraries(ddpnav_ros_graph_test PRIVATE ddpnav_ros ddpnav_bench GTest::gtest)
target_compile_definitions(ddpnav_ros_graph_test PRIVATE DDPNAV_BARN_DIR="${DDPNAV_BARN_DIR}")  # ddpnav run, in-process
set_target_properties(ddpnav_node ddpnav_sim_node ddpnav_ros_graph_test PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${ros_package_dir})

# Without a master: the controller core (watchdog, goals, no allocation) and the parameter mapping.
add_executable(test_ros test/controller_core_test.cpp ${CMAKE_SOURCE_DIR}/tests/planning/allocation_counter.cpp)
target_link_libraries(test_ros PRIVATE ddpnav_ros GTest::gtest GTest::gtest_main)
target_include_directories(test_ros PRIVATE ${CMAKE_SOURCE_DIR}/tests/planning)
target_compile_definitions(test_ros PRIVATE DDPNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_ros DISCOVERY_TIMEOUT 60)

# The conversion overhead per cycle (Google Benchmark): scan + odometry in, Twist out.
add_executable(ddpnav_ros_benchmarks bench/conversion_benchmark.cpp)
target_link_libraries(ddpnav_ros_benchmarks PRIVATE ddpnav_ros benchmark::benchmark benchmark::benchmark_main)
