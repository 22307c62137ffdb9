add_subdirectory(math)
add_subdirectory(config)
add_subdirectory(io)
add_subdirectory(sim)
