cmake_minimum_required(VERSION 3.20)
project(kobuki_ros_interfaces)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME} msg/BumperEvent.msg )
include(${CMAKE_CURRENT_SOURCE_DIR}/../drop_missing_includes.cmake)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
