// The translation unit that builds the precompiled header (cmake/MimicPch.cmake).
