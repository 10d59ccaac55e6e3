# proto: the ViRep IDL, its type support generated at build time by fastddsgen (never
# committed), the one wire <-> core conversion (wire.cc) and the DDS adapter (dds/bus.cc, the
# only translation unit with Fast DDS participant headers). Built when Fast DDS is found.
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
find_program(FASTDDSGEN fastddsgen)
if(NOT fastrtps_FOUND OR NOT fastcdr_FOUND OR NOT FASTDDSGEN)
  message(STATUS "virep: Fast DDS or fastddsgen not found: no proto, server or virep-teach")
  set(VIREP_HAVE_DDS OFF PARENT_SCOPE)
  return()
endif()
set(VIREP_HAVE_DDS ON PARENT_SCOPE)

set(GEN_ROOT ${CMAKE_CURRENT_BINARY_DIR}/include)
set(GEN_DIR ${GEN_ROOT}/proto/gen)
set(GEN_SRCS ${GEN_DIR}/Virep.cxx ${GEN_DIR}/VirepPubSubTypes.cxx)
add_custom_command(OUTPUT ${GEN_SRCS} ${GEN_DIR}/Virep.h ${GEN_DIR}/VirepPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND ${FASTDDSGEN} -cs -replace -d ${GEN_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/idl/Virep.idl
  DEPENDS idl/Virep.idl
  COMMENT "fastddsgen idl/Virep.idl")
# Generated code is not ours to warn about.
add_library(virep_proto_types STATIC ${GEN_SRCS})
target_include_directories(virep_proto_types SYSTEM PUBLIC ${GEN_ROOT})
target_link_libraries(virep_proto_types PUBLIC fastrtps fastcdr)

add_library(virep_proto wire.cc dds/bus.cc)
add_library(virep::proto ALIAS virep_proto)
target_include_directories(virep_proto PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_proto PUBLIC virep_proto_types virep::geometry PRIVATE virep::warnings)

# Server side: simulation state to wire messages.
add_library(virep_proto_sim sim_wire.cc)
add_library(virep::proto_sim ALIAS virep_proto_sim)
target_link_libraries(virep_proto_sim PUBLIC virep::proto virep::dlo virep::contact PRIVATE virep::warnings)
