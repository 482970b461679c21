# ROS 2's view of the wire: the message package ros2/drcmpc_msgs/ matches idl/drcmpc.idl field
# for field (ROS 2 is not installable here; tests/cyclone/ checks the names through discovery).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME ros2.msg_matches_idl
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/msg_idl_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(ros2.msg_matches_idl PROPERTIES TIMEOUT 60 LABELS ros2)
