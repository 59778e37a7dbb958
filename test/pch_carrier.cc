// Carries the tests' precompiled header (test/CMakeLists.txt, SKYGRAPH_PCH).
