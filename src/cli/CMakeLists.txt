# The `mouthpiece` command: every subcommand's options (CLI11) and work in
# mp_cli, which the option-parsing tests link too; main.cpp only dispatches.
add_library(mp_cli STATIC
  option_checks.cpp
  command_line.cpp
  clip_list.cpp
  render_video.cpp
  avatar_export.cpp
  cmd_info.cpp
  cmd_train.cpp
  cmd_synth.cpp
  cmd_face.cpp
  cmd_landmarks.cpp
  cmd_corpus.cpp
  cmd_mfcc.cpp
  cmd_aam.cpp
  cmd_render.cpp
  cmd_eval.cpp
)
target_link_libraries(mp_cli PUBLIC mp_experiment CLI11::CLI11)
target_compile_options(mp_cli PRIVATE -Wall -Wextra)

add_executable(mouthpiece main.cpp)
target_link_libraries(mouthpiece PRIVATE mp_cli)
target_compile_options(mouthpiece PRIVATE -Wall -Wextra)
