# The Python decoder of the pose link (tools/stereohand_link.py) against the protocol's test
# vectors: it needs only a Python 3 interpreter, no build.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "No Python 3 interpreter: test_link_py is not registered")
  return()
endif()
add_test(NAME test_link_py
         COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_LIST_DIR}/test_link_py.py -v)
set_tests_properties(test_link_py PROPERTIES TIMEOUT 120 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
# Cross builds run the same interpreter on the same files: once, on the host build, is enough.
if(NOT CMAKE_CROSSCOMPILING)
  set_tests_properties(test_link_py PROPERTIES LABELS unit COST ${cost_unit})
endif()
