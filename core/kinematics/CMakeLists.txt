# Built-in robot models: resources/robots/*.json compiled in, so no file is needed at run time.
set(generated ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp)
drawerbench_embed_json(${generated} core/kinematics/builtin_models.hpp
  drawerbench::kinematics::detail builtin_model_texts BuiltinModelText
  ${PROJECT_SOURCE_DIR}/resources/robots/*.json)

drawerbench_module(kinematics
  SOURCES robot_model.cpp forward_kinematics.cpp inverse_kinematics.cpp collision.cpp ${generated}
  PUBLIC_DEPS DrawerBench::geometry)
