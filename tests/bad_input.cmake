# Bad input through the real CLI (issue 5): every file of tests/bad_inputs/ and the assimp test
# models known to be broken, run by `ropetrace bvh FILE` (scenes) or `ropetrace rays` (ray files).
# Each must exit 2 with one stderr line naming the file - or 0 with one warning line where
# skipping is right (non-finite vertices: their triangles are dropped and counted). Under the asan
# preset the same tests run sanitized (tools/sanitize.sh), so a leak or a memory error fails them.
if(TARGET ropetrace)
  set(RT_BAD ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs)
  set(RT_BAD_CHECK sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_check.sh)
  # scene files: name -> expected exit code
  set(RT_BAD_SCENES
    empty.glb=2 truncated.glb=2 bad_magic.glb=2 glb_huge_chunk.glb=2 glb_short_length.glb=2
    malformed_json.gltf=2 missing_bin.gltf=2 index_out_of_range.gltf=2 accessor_out_of_bounds.gltf=2
    mesh_out_of_range.gltf=2 node_cycle.gltf=2 node_self_child.gltf=2 required_extension.gltf=2
    gltf_1_0.gltf=2 absurd_count.gltf=2 absurd_index_count.gltf=2 absurd_buffer_length.gltf=2
    bad_component_type.gltf=2 nan_positions.gltf=0 inf_positions.gltf=0 morph_bad_weights.gltf=2)
  foreach(entry ${RT_BAD_SCENES})
    string(REPLACE "=" ";" kv ${entry})
    list(GET kv 0 file)
    list(GET kv 1 rc)
    add_test(NAME bad_input_${file} COMMAND ${RT_BAD_CHECK} ${rc} ${file} $<TARGET_FILE:ropetrace> bvh ${RT_BAD}/${file})
    set_tests_properties(bad_input_${file} PROPERTIES LABELS bad_input TIMEOUT 60)
  endforeach()
  # bad animation data (written by test_anim): loads as stored, refused where --time uses it
  foreach(file anim_bad_decreasing.gltf anim_bad_cubic_count.gltf anim_bad_rotation_type.gltf
               anim_bad_interpolation.gltf anim_bad_nan_time.gltf morph_bad_channel.gltf)
    add_test(NAME bad_input_${file} COMMAND ${RT_BAD_CHECK} 2 ${file} $<TARGET_FILE:ropetrace> bvh ${RT_BAD}/${file} --time 0.5)
    set_tests_properties(bad_input_${file} PROPERTIES LABELS bad_input TIMEOUT 60)
  endforeach()
  # assimp-testmodels known to fail (and one that loads with a warning: infinite positions)
  set(RT_ASSIMP /usr/share/assimp/models/glTF2)
  set(RT_BAD_ASSIMP
    MissingBin/BoxTextured.gltf=2 IndexOutOfRange/IndexOutOfRange.gltf=2
    IndexOutOfRange/AllIndicesOutOfRange.gltf=2 RecursiveNodes/RecursiveNodes.gltf=2
    SchemaFailures/sceneWrongType.gltf=2 draco/2CylinderEngine.gltf=2
    BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf=2 BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb=0)
  foreach(entry ${RT_BAD_ASSIMP})
    string(REPLACE "=" ";" kv ${entry})
    list(GET kv 0 file)
    list(GET kv 1 rc)
    if(EXISTS ${RT_ASSIMP}/${file})
      string(REPLACE "/" "_" tname ${file})
      add_test(NAME bad_input_assimp_${tname} COMMAND ${RT_BAD_CHECK} ${rc} ${file} $<TARGET_FILE:ropetrace> bvh ${RT_ASSIMP}/${file})
      set_tests_properties(bad_input_assimp_${tname} PROPERTIES LABELS bad_input TIMEOUT 60)
    endif()
  endforeach()
  # ray files, against builtin:cornell (rays_empty.bin: zero rays is a valid, empty answer)
  foreach(file rays_truncated.bin rays_nan_tmin.bin rays_tmin_gt_tmax.bin rays_zero_dir.bin
               rays_inf_origin.bin rays_nan_dir.bin)
    add_test(NAME bad_input_${file} COMMAND ${RT_BAD_CHECK} 2 ${file} $<TARGET_FILE:ropetrace> rays builtin:cornell
             --rays ${RT_BAD}/${file} --hits ${CMAKE_BINARY_DIR}/bad_input_${file}.hits)
    set_tests_properties(bad_input_${file} PROPERTIES LABELS bad_input TIMEOUT 60)
  endforeach()
  add_test(NAME bad_input_rays_empty.bin COMMAND ${CMAKE_COMMAND} -E env sh -c
           "$<TARGET_FILE:ropetrace> rays builtin:cornell --rays ${RT_BAD}/rays_empty.bin --hits ${CMAKE_BINARY_DIR}/bad_input_empty.hits && test -f ${CMAKE_BINARY_DIR}/bad_input_empty.hits && ! test -s ${CMAKE_BINARY_DIR}/bad_input_empty.hits")
  # a direction beyond Embree's valid range (1e30 > FLT_LARGE): the oracle must refuse it, not abort
  if(RT_WITH_EMBREE)
    add_test(NAME bad_input_rays_huge_dir_embree COMMAND ${RT_BAD_CHECK} 2 rays_huge_dir.bin $<TARGET_FILE:ropetrace> rays
             builtin:cornell --backend embree --rays ${RT_BAD}/rays_huge_dir.bin --hits ${CMAKE_BINARY_DIR}/bad_input_huge.hits)
    set_tests_properties(bad_input_rays_huge_dir_embree PROPERTIES LABELS bad_input TIMEOUT 60)
  endif()
  add_test(NAME bad_input_rays_huge_dir_cpu COMMAND $<TARGET_FILE:ropetrace> rays builtin:cornell
           --rays ${RT_BAD}/rays_huge_dir.bin --hits ${CMAKE_BINARY_DIR}/bad_input_huge_cpu.hits)
  set_tests_properties(bad_input_rays_huge_dir_cpu PROPERTIES LABELS bad_input TIMEOUT 60)
endif()
