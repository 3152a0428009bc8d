// The test targets' precompiled header: the library one plus GoogleTest (cmake/MimicPch.cmake).
#pragma once
#include <gtest/gtest.h>
#include "mimic_pch.hpp"
