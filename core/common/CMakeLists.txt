drawerbench_module(common
  SOURCES input_error.cpp json_fields.cpp file_io.cpp statistics.cpp text.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
