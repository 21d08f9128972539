# youbotctl: the youbot robot service from the command line (C++ gRPC client).

# grpc.health.v1 stubs for `youbotctl health`, from Debian's grpc-proto.
find_file(YOUBOTCTL_HEALTH_PROTO grpc/health/v1/health.proto
  PATHS /usr/share/grpc-proto /usr/include /usr/local/include
  NO_DEFAULT_PATH)
if(NOT YOUBOTCTL_HEALTH_PROTO)
  message(WARNING "youbotctl: grpc/health/v1/health.proto not found (Debian package "
                  "grpc-proto); youbotctl is not built")
  return()
endif()
get_filename_component(_health_dir ${YOUBOTCTL_HEALTH_PROTO} DIRECTORY)
get_filename_component(_health_root ${_health_dir}/../../.. ABSOLUTE)
set(_health_out ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_health_base ${_health_out}/grpc/health/v1/health)
file(MAKE_DIRECTORY ${_health_out})
add_custom_command(
  OUTPUT ${_health_base}.pb.cc ${_health_base}.pb.h
         ${_health_base}.grpc.pb.cc ${_health_base}.grpc.pb.h
  COMMAND protobuf::protoc
    --proto_path=${_health_root}
    --cpp_out=${_health_out}
    --grpc_out=${_health_out}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    ${YOUBOTCTL_HEALTH_PROTO}
  DEPENDS ${YOUBOTCTL_HEALTH_PROTO}
  COMMENT "protoc grpc/health/v1/health.proto (youbotctl)")
add_library(youbotctl_health_proto STATIC ${_health_base}.pb.cc ${_health_base}.grpc.pb.cc)
target_include_directories(youbotctl_health_proto PUBLIC ${_health_out})
target_link_libraries(youbotctl_health_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_options(youbotctl_health_proto PRIVATE -w)

add_executable(youbotctl
  youbotctl/main.cc
  youbotctl/args.cc
  youbotctl/commands.cc
  youbotctl/format.cc
  youbotctl/interrupts.cc
  youbotctl/session.cc
  youbotctl/robot.cc
  youbotctl/simulation.cc
  youbotctl/missions.cc
  youbotctl/maps.cc)
target_include_directories(youbotctl PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbotctl PRIVATE youbot_proto youbotctl_health_proto gRPC::grpc++
                      Threads::Threads)
