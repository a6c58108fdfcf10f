add_subdirectory(math)
add_subdirectory(vs)
add_subdirectory(cli)
