# The live 3D view is Python (websockets) + a static page with three.js from npm;
# this puts a launcher next to the other executables.
configure_file(ht-viewer.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/ht-viewer @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
