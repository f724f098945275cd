# Modules, bottom-up: each depends only on the ones above it.
add_subdirectory(testing)
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(image)
add_subdirectory(camera)
add_subdirectory(io)
add_subdirectory(synth)
add_subdirectory(odometry)
