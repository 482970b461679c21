# One binary per concept; every test is registered with ctest through gtest_discover_tests.
function(drcmpc_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE drcmpc_core drcmpc_io drcmpc_trainer GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

drcmpc_test(ocp_derivatives_test)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/certified_bound_test.cpp)
  drcmpc_test(certified_bound_test)
endif()
