#pragma once
// The link between an IDL-generated message class and the DDS backends. Only the declaration is
// visible here; the definitions are generated (build/idl/type_support.cpp) and compiled into
// mimic_msgs, so no vendor header reaches component code.
namespace mimic::dds {

struct TypeSupport;

template <class T>
const TypeSupport& type_support();

}  // namespace mimic::dds
