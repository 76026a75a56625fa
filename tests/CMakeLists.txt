# One GoogleTest executable per folder of tests/ (tests/<name>/*.cpp ->
# test_<name>), discovered by ctest.  Tests that drive the CLI get its path
# as BIONICWEAR_CLI; tests that read study/design files get the source root
# as BIONICWEAR_SOURCE_DIR.
include(GoogleTest)
file(GLOB BIONICWEAR_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${BIONICWEAR_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(srcs)
      add_executable(test_${name} ${srcs})
      target_link_libraries(test_${name} PRIVATE bionicwear_studies GTest::gtest_main bionicwear_warnings)
      target_compile_definitions(test_${name} PRIVATE
        BIONICWEAR_CLI="$<TARGET_FILE:bionicwear>"
        BIONICWEAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        BIONICWEAR_MPIEXEC="${MPIEXEC_EXECUTABLE}")
      add_dependencies(test_${name} bionicwear)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()
