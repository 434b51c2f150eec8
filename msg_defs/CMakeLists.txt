cmake_minimum_required(VERSION 3.16)
project(graspil_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(diagnostic_msgs REQUIRED)

set(msg_files
  "msg/FingertipForceCommand.msg"
  "msg/Contact.msg"
  "msg/ContactState.msg"
  "msg/GraspTension.msg"
  "msg/SkillTrajectory.msg"
)
set(srv_files
  "srv/Learn.srv"
  "srv/Reproduce.srv"
  "srv/StartRecording.srv"
  "srv/StopRecording.srv"
  "srv/SetObject.srv"
  "srv/PerformDemonstration.srv"
)

# On a ROS 2 install (colcon) this block finds the system Python; with the PyPI wheels it
# is also needed to repair their imported targets (see below).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  DEPENDENCIES std_msgs geometry_msgs diagnostic_msgs
)

# The Jazzy wheels on PyPI were built on a manylinux image: every imported
# *__rosidl_generator_py target carries that machine's Python include directory
# (/opt/python/cp311-cp311/include/python3.11), which does not exist here, so the
# generated Python extension would fail to configure. Replace such include directories
# with this interpreter's Python and NumPy include directories. On a normal ROS install
# no imported target points under /opt/python/ and this loop changes nothing.
get_property(_graspil_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _graspil_imported)
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_dirs)
    set(_fixed "")
    set(_changed FALSE)
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^/opt/python/")
        set(_changed TRUE)
      else()
        list(APPEND _fixed "${_dir}")
      endif()
    endforeach()
    if(_changed)
      list(APPEND _fixed ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
      list(REMOVE_DUPLICATES _fixed)
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
      message(STATUS "graspil_interfaces: repaired wheel include path of ${_target}")
    endif()
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
