# The message wheels export CMake targets whose include directories are those of the machine that built
# them (its Python and NumPy headers); CMake refuses an imported target with a directory that does not
# exist. Keep only the directories that exist here (and generator expressions); rosidl_generator_py adds
# this machine's Python and NumPy include directories itself.
get_property(imported_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(target IN LISTS imported_targets)
  get_target_property(includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(includes)
    set(existing "")
    foreach(dir IN LISTS includes)
      if(EXISTS "${dir}" OR dir MATCHES "^\\$<")
        list(APPEND existing "${dir}")
      endif()
    endforeach()
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${existing}")
  endif()
endforeach()
