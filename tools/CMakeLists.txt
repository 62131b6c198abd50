# Developer tools (not installed): the generator of sample_data/.
add_executable(make_sample_data make_sample_data.cpp)
target_link_libraries(make_sample_data PRIVATE georient georient_warnings)
