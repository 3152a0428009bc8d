# Compiler flags, warnings and sanitizers for every mimic target: one place.
add_library(mimic_options INTERFACE)
target_compile_options(mimic_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${MIMIC_WERROR}>:-Werror>)

if(MIMIC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MIMIC_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# mimic_fuzz_target(<name> SOURCES <files> LIBS <libs>): a libFuzzer executable (preset "fuzz",
# clang). Registered with ctest as a short smoke run; longer runs: tests/fuzz/run.sh.
function(mimic_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT MIMIC_FUZZ)
    return()
  endif()
  if(NOT TARGET mimic_fuzzers)
    add_custom_target(mimic_fuzzers)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(mimic_fuzzers ${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  add_test(NAME fuzz_smoke_${name} COMMAND ${name} -max_total_time=20 -rss_limit_mb=2048)
  set_tests_properties(fuzz_smoke_${name} PROPERTIES TIMEOUT 120 LABELS fuzz)
endfunction()

# mimic_collect_targets(<dir> <out> TYPES...): every target of dir and its subdirectories whose
# TYPE is one of TYPES (the install set, the precompiled-header consumers).
function(mimic_collect_targets dir out)
  set(found "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type IN_LIST ARGN)
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(s IN LISTS subdirs)
    mimic_collect_targets(${s} sub ${ARGN})
    list(APPEND found ${sub})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
