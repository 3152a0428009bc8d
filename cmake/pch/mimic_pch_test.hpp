// The test targets' precompiled header: the library one plus GoogleTest (cmake/MimicPch.cmake).
#pragma once
#include "mimic_pch.hpp"
#include <gtest/gtest.h>
