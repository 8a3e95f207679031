# libFuzzer targets for the parsers of outside data, built by the `fuzz` preset (clang,
# ASan + UBSan) and run by tools/run-fuzz for a bounded time on their seed corpora.
add_custom_target(fuzzers)
function(sh_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name})
endfunction()

sh_fuzzer(fuzz_config sh_config)
sh_fuzzer(fuzz_calibration sh_rectify)
sh_fuzzer(fuzz_profile sh_pipeline ZLIB::ZLIB)
sh_fuzzer(fuzz_rig sh_input)
sh_fuzzer(fuzz_link_decoder sh_link_protocol)
sh_fuzzer(fuzz_link_command sh_link_protocol)
