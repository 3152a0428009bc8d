# libFuzzer targets for every parser of external bytes. Each component adds its own with
# mimic_fuzz_target(); the facade's CDR deserialiser and the config loader live here.
# fuzz_cdr: the Cyclone backend's CDR decoder; fuzz_cdr_fast: the Fast DDS backend's
mimic_fuzz_target(fuzz_cdr SOURCES cdr_fuzz.cpp LIBS mimic_core)
mimic_fuzz_target(fuzz_cdr_fast SOURCES cdr_fuzz.cpp LIBS mimic_core)
target_include_directories(fuzz_cdr PRIVATE ${PROJECT_SOURCE_DIR}/libs/core/internal)
target_include_directories(fuzz_cdr_fast PRIVATE ${PROJECT_SOURCE_DIR}/libs/core/internal)
target_compile_definitions(fuzz_cdr_fast PRIVATE MIMIC_CDR_FUZZ_FAST)
mimic_fuzz_target(fuzz_config SOURCES config_fuzz.cpp LIBS mimic_core)
mimic_fuzz_target(fuzz_png SOURCES png_fuzz.cpp LIBS mimic_png)
