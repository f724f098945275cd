// Compiled only to build a precompiled header (cmake/MgsoPrecompiledHeaders.cmake).
