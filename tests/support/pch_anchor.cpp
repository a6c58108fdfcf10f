// The translation unit that builds the tests' precompiled header
// (tests/CMakeLists.txt, servosim_test_pch); it holds nothing else.
