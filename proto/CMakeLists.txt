# youbot_proto: C++ messages and gRPC stubs generated from proto/youbot/v1.
set(YOUBOT_PROTOS common simulation robot mission map dashboard)
set(YOUBOT_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${YOUBOT_PROTO_OUT})
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(YOUBOT_PROTO_SRCS)
foreach(name ${YOUBOT_PROTOS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/youbot/v1/${name}.proto)
  set(out ${YOUBOT_PROTO_OUT}/youbot/v1/${name})
  add_custom_command(
    OUTPUT ${out}.pb.cc ${out}.pb.h ${out}.grpc.pb.cc ${out}.grpc.pb.h
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${YOUBOT_PROTO_OUT}
      --grpc_out=${YOUBOT_PROTO_OUT}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${src}
    DEPENDS ${src}
    COMMENT "protoc youbot/v1/${name}.proto")
  list(APPEND YOUBOT_PROTO_SRCS ${out}.pb.cc ${out}.grpc.pb.cc)
endforeach()

add_library(youbot_proto STATIC ${YOUBOT_PROTO_SRCS})
target_include_directories(youbot_proto PUBLIC ${YOUBOT_PROTO_OUT})
target_link_libraries(youbot_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_options(youbot_proto PRIVATE -w)
