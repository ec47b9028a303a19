# The replay page's files: the template (replay/replay.html) and one script
# and one style sheet bundled by esbuild from replay/*.js, three.js and uPlot
# (tools/web/node_modules, installed by tools/bootstrap.sh with `npm ci` from
# package-lock.json; nothing is fetched here). `recoil` inlines them into
# every replay.html it writes; it looks for them in <prefix>/${RECOIL_REPLAY_RELDIR},
# which is where they are in the build tree and in an install.
set(web_modules ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
set(esbuild ${web_modules}/esbuild/bin/esbuild)
foreach(needed ${esbuild} ${web_modules}/three/package.json ${web_modules}/uplot/package.json)
  if(NOT EXISTS ${needed})
    message(FATAL_ERROR "${needed} is missing: the replay page is built from tools/web/node_modules. "
                        "Run tools/bootstrap.sh (it runs `npm ci` in tools/web).")
  endif()
endforeach()

set(out_dir ${PROJECT_BINARY_DIR}/${RECOIL_REPLAY_RELDIR})
file(GLOB page_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/replay/*.js ${CMAKE_CURRENT_SOURCE_DIR}/replay/*.css)
add_custom_command(
  OUTPUT ${out_dir}/replay.js ${out_dir}/replay.css
  COMMAND ${esbuild} ${CMAKE_CURRENT_SOURCE_DIR}/replay/main.js --bundle --minify --format=iife --target=es2020
          --legal-comments=eof --log-level=warning --outfile=${out_dir}/replay.js
  DEPENDS ${page_sources} ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the replay page's script (three.js, uPlot) with esbuild")
add_custom_command(
  OUTPUT ${out_dir}/replay.html
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html ${out_dir}/replay.html
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html)
add_custom_target(recoil_replay_assets ALL DEPENDS ${out_dir}/replay.js ${out_dir}/replay.css ${out_dir}/replay.html)
install(FILES ${out_dir}/replay.js ${out_dir}/replay.css ${out_dir}/replay.html DESTINATION ${RECOIL_REPLAY_RELDIR})
