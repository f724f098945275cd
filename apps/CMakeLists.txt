add_subdirectory(mgso)
