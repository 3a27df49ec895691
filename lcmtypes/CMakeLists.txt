# Generates the C++, Python and Java bindings of every lcmtypes/*.lcm with lcm-gen.
#   C++   -> <build>/lcmtypes/cpp/auvsil/*.hpp   (target auvsil_lcmtypes, header-only; string
#            lengths <= 0 refused by the decoders: harden_cpp.cmake)
#   Python-> <source>/build/python/auvsil/*.py   (one place for every preset; tools/auvsil finds it)
#   Java  -> <build>/lcmtypes/auvsil_lcmtypes.jar (for lcm-spy)
file(GLOB AUVSIL_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
list(SORT AUVSIL_LCM_FILES)

set(_cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(_py_dir ${PROJECT_SOURCE_DIR}/build/python)
set(_java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(_cpp_out "")
set(_py_out "")
set(_java_out "")
foreach(f ${AUVSIL_LCM_FILES})
  get_filename_component(t ${f} NAME_WE)
  list(APPEND _cpp_out ${_cpp_dir}/auvsil/${t}.hpp)
  list(APPEND _py_out ${_py_dir}/auvsil/${t}.py)
  list(APPEND _java_out ${_java_dir}/auvsil/${t}.java)
endforeach()

add_custom_command(
  OUTPUT ${_cpp_out}
  COMMAND lcm-gen --cpp --cpp-std c++11 --cpp-hpath ${_cpp_dir} ${AUVSIL_LCM_FILES}
  COMMAND ${CMAKE_COMMAND} -DDIR=${_cpp_dir}/auvsil -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_cpp.cmake
  DEPENDS ${AUVSIL_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/harden_cpp.cmake
  COMMENT "lcm-gen: C++ types")
add_custom_command(
  OUTPUT ${_py_out}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_py_dir}/auvsil
  COMMAND lcm-gen --python --ppath ${_py_dir} ${AUVSIL_LCM_FILES}
  DEPENDS ${AUVSIL_LCM_FILES}
  COMMENT "lcm-gen: Python types")
add_custom_target(auvsil_lcmtypes_gen ALL DEPENDS ${_cpp_out} ${_py_out})

add_library(auvsil_lcmtypes INTERFACE)
add_dependencies(auvsil_lcmtypes auvsil_lcmtypes_gen)
target_include_directories(auvsil_lcmtypes SYSTEM INTERFACE ${_cpp_dir})
target_link_libraries(auvsil_lcmtypes INTERFACE lcm)

if(AUVSIL_BUILD_JAVA)
  find_package(Java COMPONENTS Development)
  get_filename_component(_lcm_prefix "${AUVSIL_LCM_LIBDIR}" DIRECTORY)
  set(LCM_JAR ${_lcm_prefix}/share/java/lcm.jar)
  if(Java_FOUND AND EXISTS ${LCM_JAR})
    set(_jar ${CMAKE_CURRENT_BINARY_DIR}/auvsil_lcmtypes.jar)
    add_custom_command(
      OUTPUT ${_jar}
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${_java_dir} ${CMAKE_CURRENT_BINARY_DIR}/classes
      COMMAND lcm-gen --java --jpath ${_java_dir} ${AUVSIL_LCM_FILES}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
      COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${LCM_JAR}
              -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${_java_out}
      COMMAND ${Java_JAR_EXECUTABLE} cf ${_jar} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
      DEPENDS ${AUVSIL_LCM_FILES}
      COMMENT "lcm-gen + javac: auvsil_lcmtypes.jar for lcm-spy")
    add_custom_target(auvsil_lcmtypes_jar ALL DEPENDS ${_jar})
  else()
    message(WARNING "No javac or lcm.jar: lcm-spy will not decode auvsil types")
  endif()
endif()

# Field documentation of every type, compiled into the runtime so each node's
# --interface prints the units and frames of what it subscribes and publishes.
set(_docs_cpp ${CMAKE_CURRENT_BINARY_DIR}/lcm_docs.cpp)
set(_docs "// Generated from lcmtypes/*.lcm by CMake. Do not edit.\n#include <map>\n#include <string>\n")
string(APPEND _docs "namespace auvsil::runtime {\nconst std::map<std::string, std::string>& lcm_type_docs() {\n")
string(APPEND _docs "  static const std::map<std::string, std::string> docs = {\n")
foreach(f ${AUVSIL_LCM_FILES})
  get_filename_component(t ${f} NAME_WE)
  file(READ ${f} _body)
  string(APPEND _docs "    {\"${t}\", R\"lcmdoc(${_body})lcmdoc\"},\n")
endforeach()
string(APPEND _docs "  };\n  return docs;\n}\n}  // namespace auvsil::runtime\n")
file(GENERATE OUTPUT ${_docs_cpp} CONTENT "${_docs}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AUVSIL_LCM_FILES})
set(AUVSIL_LCM_DOCS_CPP ${_docs_cpp} PARENT_SCOPE)

# corrupt_to_nan(msg) for every type: sets each double/float field (arrays element by
# element) to NaN, for the runtime's "corrupt" channel fault (docs/faults.md).
set(_corrupt_hpp ${_cpp_dir}/auvsil/corrupt_gen.hpp)
set(_corrupt "// Generated from lcmtypes/*.lcm by CMake. Do not edit.\n#pragma once\n#include <limits>\n")
foreach(f ${AUVSIL_LCM_FILES})
  get_filename_component(t ${f} NAME_WE)
  string(APPEND _corrupt "#include \"auvsil/${t}.hpp\"\n")
endforeach()
string(APPEND _corrupt "namespace auvsil {\n")
foreach(f ${AUVSIL_LCM_FILES})
  get_filename_component(t ${f} NAME_WE)
  # Brackets would upset CMake's list splitting: read them as < and >.
  file(READ ${f} _text)
  string(REPLACE "[" "<" _text "${_text}")
  string(REPLACE "]" ">" _text "${_text}")
  string(REPLACE ";" "" _text "${_text}")
  string(REPLACE "\n" ";" _lines "${_text}")
  string(APPEND _corrupt "inline void corrupt_to_nan([[maybe_unused]] ${t}& m) {\n")
  foreach(l ${_lines})
    if(l MATCHES "^[ \t]*(double|float)[ \t]+([A-Za-z0-9_]+)[ \t]*(<([A-Za-z0-9_]+)>)?")
      set(_ty ${CMAKE_MATCH_1})
      set(_name ${CMAKE_MATCH_2})
      set(_n ${CMAKE_MATCH_4})
      if(_n)
        if(_n MATCHES "^[0-9]+$")
          string(APPEND _corrupt "  for (int i = 0; i < ${_n}; ++i) m.${_name}[i] = std::numeric_limits<${_ty}>::quiet_NaN();\n")
        else()
          string(APPEND _corrupt "  for (auto& v : m.${_name}) v = std::numeric_limits<${_ty}>::quiet_NaN();\n")
        endif()
      else()
        string(APPEND _corrupt "  m.${_name} = std::numeric_limits<${_ty}>::quiet_NaN();\n")
      endif()
    endif()
  endforeach()
  string(APPEND _corrupt "}\n")
endforeach()
string(APPEND _corrupt "}  // namespace auvsil\n")
file(GENERATE OUTPUT ${_corrupt_hpp} CONTENT "${_corrupt}")
