# libFuzzer targets for every parser of external bytes. Each component adds its own with
# mimic_fuzz_target(); the facade's CDR deserialiser and the config loader live here.
mimic_fuzz_target(fuzz_cdr SOURCES cdr_fuzz.cpp LIBS mimic_core)
target_include_directories(fuzz_cdr PRIVATE ${PROJECT_SOURCE_DIR}/components/core/internal)
mimic_fuzz_target(fuzz_config SOURCES config_fuzz.cpp LIBS mimic_core)
mimic_fuzz_target(fuzz_png SOURCES png_fuzz.cpp LIBS mimic_png)
