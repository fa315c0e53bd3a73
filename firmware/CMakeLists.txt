betamu_add_subdirectories()
