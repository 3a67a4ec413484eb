# Scheduling hints for `ctest -j`: the slowest unit tests, with the seconds each took under the
# sanitizers (build/asan, 2 cores, ctest -j 2), so that they start first. ctest runs tests in
# descending cost; in a clean build it has no timings of its own yet (it keeps them in
# Testing/Temporary/CTestCostData.txt and prefers those later), and a long test drawn last would
# run alone at the end, the other core idle. Included after each directory's discovered Catch2
# tests (hrad_add_test); a name that is not a test of the directory is ignored. A hint, not a
# check: a renamed test only loses its place in the queue.
set_tests_properties("test_hierarchical:A closed box of 9 600 faces: the furnace's analytic B and the energy balance" PROPERTIES COST 38)
set_tests_properties("test_classic_cornell:Cornell box: classic gathering at a fine mesh agrees with hierarchical at a small eps" PROPERTIES COST 34)
set_tests_properties("test_bake_scene:Lightmaps on a wall standing on a floor: no light or shadow leaks, padded borders" PROPERTIES COST 24)
set_tests_properties("test_hierarchical:Energy balance on the Cornell box: emitted = absorbed + escaped (Monte Carlo)" PROPERTIES COST 23)
set_tests_properties("test_hierarchical:Extremes: the Cornell box scaled by 1e-4 and 1e4 and moved far from the origin gives the same hierarchy and radiosities" PROPERTIES COST 17)
set_tests_properties("test_hierarchical:Memory: a limit stops refinement short of it and says so, and a linking that cannot fit is refused" PROPERTIES COST 14)
set_tests_properties("test_classic:Progressive refinement converges to the solution of its system" PROPERTIES COST 13)
set_tests_properties("test_hierarchical:Energy: in every test scene emitted = absorbed + escaped, and every B is finite and non-negative" PROPERTIES COST 13)
set_tests_properties("test_hierarchical:Determinism: SerialExecutor, TbbExecutor(1) and TbbExecutor(2) agree bit for bit" PROPERTIES COST 8)
set_tests_properties("test_hierarchical:Extremes: emission from 1e-6 to 1e9 scales B linearly, with the same hierarchy" PROPERTIES COST 7)
set_tests_properties("test_dynamic:Dynamic radiosity: twenty frames of 5 mm do not drift from a full solve" PROPERTIES COST 9)
set_tests_properties("test_dynamic:Dynamic radiosity: a moved block against a full solve of the moved scene" PROPERTIES COST 8)
