cmake_minimum_required(VERSION 3.16)
project(aita_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
# Python3 is also what rosidl_generator_py builds against; we need its include dirs below.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Assignment.msg"
  "msg/RobotStatus.msg"
  "msg/StatusRows.msg"
  "msg/RobotStatuses.msg"
  "msg/WorldSensing.msg"
  "msg/RadioDelivery.msg"
  "msg/RadioStats.msg"
  "msg/DemandSupply.msg"
  "msg/WorldSnapshot.msg"
  "msg/WorldStep.msg"
  "msg/NestReady.msg"
  "msg/RecorderReady.msg"
  "msg/RobotsReady.msg"
  "msg/RadioReady.msg"
  "srv/Report.srv"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

# The PyPI ROS wheels export CMake targets whose include directories point at the
# machine that built the wheels (/opt/python/...). CMake's generate step rejects
# paths that do not exist, so replace them with this interpreter's include dirs.
get_directory_property(_imported IMPORTED_TARGETS)
foreach(_target ${_imported})
  if(_target MATCHES "__rosidl_generator_py$")
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    set(_kept "")
    if(_dirs)
      foreach(_dir ${_dirs})
        if(NOT _dir MATCHES "^/opt/python/")
          list(APPEND _kept "${_dir}")
        endif()
      endforeach()
    endif()
    list(APPEND _kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
