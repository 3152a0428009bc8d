# mimic_security: a secure deployment's files (CAs, identities, CRL, S/MIME-signed governance and
# permissions derived from the roles of the topic catalogue) and the checks a participant makes
# before it hands them to its DDS vendor. OpenSSL 3; no DDS. Used by mimic_core (checks) and
# `mimic security` (init | issue | revoke | show).
find_package(OpenSSL 3 REQUIRED)
find_package(tinyxml2 REQUIRED)
add_library(mimic_security STATIC src/ossl.cpp src/identity.cpp src/deployment.cpp)
target_include_directories(mimic_security PUBLIC include
  # mimic/core/expected.hpp only (header-only: tl::expected)
  ${PROJECT_SOURCE_DIR}/libs/core/include)
target_link_libraries(mimic_security PUBLIC tl::expected
  PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2 yaml-cpp mimic_options)
