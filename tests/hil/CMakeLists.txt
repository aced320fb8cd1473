# hil/ tests, mirroring its folders.
add_subdirectory(runtime)
add_subdirectory(sil)
add_subdirectory(experiments)
add_subdirectory(apps)
