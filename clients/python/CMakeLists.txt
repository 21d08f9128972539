# youbot_client: Python gRPC stubs generated from proto/ into youbot_client/_gen/ (ignored
# by git). _codegen.py runs the system protoc with grpc_python_plugin, or
# `python3 -m grpc_tools.protoc -I<repo>/proto --python_out --grpc_python_out` where that
# compiles the protos (Debian's grpc-tools bundles a protoc too old for proto3 `optional`),
# plus grpc.health.v1 for grpcio without grpc_health. The package regenerates on first
# import when the folder is missing or stale, so a checkout without a build works too.
set(YOUBOT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with python3-grpcio for the client and its tests")
set(YOUBOT_PY_CLIENT_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "clients/python")
set(YOUBOT_PY_GEN ${CMAKE_CURRENT_SOURCE_DIR}/youbot_client/_gen)

file(GLOB YOUBOT_PY_PROTOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/proto/youbot/v1/*.proto)
add_custom_command(
  OUTPUT ${YOUBOT_PY_GEN}/.stamp
  COMMAND ${YOUBOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/youbot_client/_codegen.py
          --proto-root ${PROJECT_SOURCE_DIR}/proto --out ${YOUBOT_PY_GEN} --force
  DEPENDS ${YOUBOT_PY_PROTOS} ${CMAKE_CURRENT_SOURCE_DIR}/youbot_client/_codegen.py
  COMMENT "Python gRPC stubs for youbot_client"
  VERBATIM)
add_custom_target(youbot_python_client ALL DEPENDS ${YOUBOT_PY_GEN}/.stamp)
