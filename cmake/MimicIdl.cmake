# mimic_idl_library(<target> IDL <files...>)
# Generates, at build time, fastddsgen C++ classes + PubSubTypes for each IDL file, and with
# cmake/mimic_idlgen.py the field reflection header and the facade's TypeSupport. The result is
# the single type system used by both DDS backends.
find_program(FASTDDSGEN fastddsgen REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

function(mimic_idl_library target)
  cmake_parse_arguments(ARG "" "" "IDL" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(sources "")
  set(headers "")
  foreach(idl ${ARG_IDL})
    get_filename_component(abs ${idl} ABSOLUTE)
    get_filename_component(base ${idl} NAME_WE)
    get_filename_component(dir ${abs} DIRECTORY)
    set(gen ${out}/${base}.cxx ${out}/${base}.h ${out}/${base}PubSubTypes.cxx ${out}/${base}PubSubTypes.h)
    # fastddsgen needs -cs (case-sensitive: `Header header;`). The generated class header pulls in a
    # Fast DDS utility header it does not use for our types; strip it so no vendor header is reachable.
    # Each IDL is generated in its own scratch directory (-t for the preprocessed copy, -d for the
    # output) and only its own four files are copied out: fastddsgen also regenerates every included
    # IDL (common.*) and by default preprocesses into /tmp/<base>.idl.cc, so parallel runs, in one
    # build tree or in two (CI builds release and ASan at once), would write the same files.
    set(scratch ${out}/scratch/${base})
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch}
      COMMAND ${FASTDDSGEN} -cs -replace -t ${scratch} -d ${scratch} ${base}.idl > ${out}/${base}.fastddsgen.log
      COMMAND sed -i "/#include <fastrtps\\/utils\\/fixed_size_string.hpp>/d" ${scratch}/${base}.h
      COMMAND ${CMAKE_COMMAND} -E copy ${scratch}/${base}.cxx ${scratch}/${base}.h ${scratch}/${base}PubSubTypes.cxx
              ${scratch}/${base}PubSubTypes.h ${out}
      WORKING_DIRECTORY ${dir}
      DEPENDS ${ARG_IDL}
      COMMENT "fastddsgen ${base}.idl"
      VERBATIM)
    list(APPEND sources ${out}/${base}.cxx ${out}/${base}PubSubTypes.cxx)
  endforeach()
  set(py ${PROJECT_SOURCE_DIR}/cmake/mimic_idlgen.py)
  add_custom_command(
    OUTPUT ${out}/mimic/msg/reflect.hpp ${out}/mimic/msg/all.hpp ${out}/type_support.cpp ${out}/mimic/msg/ros2_definitions.hpp
    COMMAND ${Python3_EXECUTABLE} ${py} --out ${out} ${ARG_IDL}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS ${ARG_IDL} ${py}
    COMMENT "mimic_idlgen: reflection + type support"
    VERBATIM)
  add_library(${target} STATIC ${sources} ${out}/type_support.cpp ${out}/mimic/msg/reflect.hpp)
  target_include_directories(${target} PUBLIC ${out} ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/libs/core/include
                                               ${PROJECT_SOURCE_DIR}/libs/core/internal)
  target_link_libraries(${target} PUBLIC fastcdr PRIVATE fastrtps)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # generated code is not ours to warn about
  target_compile_options(${target} PRIVATE -w)
endfunction()
