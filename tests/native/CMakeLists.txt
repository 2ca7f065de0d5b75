find_package(GTest REQUIRED)
include(GoogleTest)

# The library's tests in one binary; each module adds its test file here.
add_executable(mp_tests
  test_container.cpp
  test_aam.cpp
  test_aam_interior.cpp
  test_corpus.cpp
  test_face.cpp
  test_media_audio_file.cpp
  test_media_video.cpp
  test_eval_baselines.cpp
  test_eval_evaluate.cpp
  test_eval_metrics.cpp
  test_eval_trajectory.cpp
  test_eval_voice_puppetry.cpp
  test_experiment_protocol.cpp
  test_audio_kaldi.cpp
  test_audio_fbank.cpp
  test_audio_vtln.cpp
  test_audio_mfcc.cpp
  test_audio_resampler.cpp
  test_audio_normalize.cpp
  test_audio_alloc.cpp
  test_gp_kernel.cpp
  test_gp_optimize.cpp
  test_gp_predict.cpp
  test_gp_sgplvm.cpp
  test_gp_data_parallel.cpp
  test_gp_alloc.cpp
  test_stats_gmm.cpp
  malloc_counter.cpp
  test_nn.cpp
  test_learn.cpp
  test_learn_grid.cpp
  test_stats_hmm.cpp
  test_stats_significance.cpp
  test_synth.cpp
  test_synth_frame_rates.cpp
  test_synth_avatar.cpp
  test_synth_face.cpp
  test_train_viseme_labels.cpp
  test_stats_softmax.cpp
  test_common.cpp
  test_hostile.cpp
  test_host_progress.cpp
)
target_link_libraries(mp_tests PRIVATE mp_experiment mp_train mp_fuzz_lib GTest::gtest_main)
# Tests find the corpus through MOUTHPIECE_SHARED (default ../shared beside the repo)
# and the committed fixtures through MOUTHPIECE_FIXTURES.
target_compile_definitions(mp_tests PRIVATE
  MP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MP_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(mp_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The command line's option parsing, every subcommand, without running anything.
add_executable(mp_cli_tests test_cli.cpp)
target_link_libraries(mp_cli_tests PRIVATE mp_cli GTest::gtest_main)
target_compile_definitions(mp_cli_tests PRIVATE
  MP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MP_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(mp_cli_tests DISCOVERY_TIMEOUT 60)

# Data-parallel training through MPI, under mpirun with one and two ranks
# (OpenMPI refuses root without the two variables; --oversubscribe lets two
# ranks run whatever the core count).
find_package(MPI REQUIRED COMPONENTS CXX)
add_executable(mp_mpi_tests test_mpi_training.cpp)
target_link_libraries(mp_mpi_tests PRIVATE mp_train GTest::gtest)
foreach(ranks 1 2)
  add_test(NAME MpiTraining.${ranks}_ranks
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe --bind-to none
                   $<TARGET_FILE:mp_mpi_tests>)
  set_tests_properties(MpiTraining.${ranks}_ranks PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
