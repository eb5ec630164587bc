add_executable(bench_bem bench_bem.cpp)
target_link_libraries(bench_bem PRIVATE efish::sim benchmark::benchmark)
efish_target_defaults(bench_bem)
