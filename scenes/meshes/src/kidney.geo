// Kidney of the paper's scene (Li et al., "A Hybrid Collision Response in a Haptic Virtual Surgery
// System"): a bean-shaped solid about 110 x 60 x 30 mm (coordinates in millimetres). The paper used
// clinical data with 1922 points / 6538 tetrahedra; this is a synthetic stand-in meshed to the same
// counts and the same tetrahedra-per-point ratio (~3.4).
//
// Shape: an ellipsoid (semi-axes 55 x 30 x 15 mm, long axis x, thin axis z) minus a sphere (r = 20 mm)
// on its -y long side, which cuts the concave hilum; the sharp rim of that cut is rounded by a 5 mm
// fillet so the surface has no crease.
//
// Sizing: 3.3 mm on the surface (a constant size restricted to the surfaces, so the surface mesh does
// not depend on how the distance field samples them) growing linearly to 6 mm at 4 mm depth. Uniform
// sizing gives ~4.2 tetrahedra per point; this grading gives ~3.5, close to the paper's 3.4.
//
// Run through ../../generate_meshes.sh (one thread, fixed seed: byte-identical output).
SetFactory("OpenCASCADE");
General.NumThreads = 1;
Mesh.RandomSeed = 1;

a = 55; b = 30; c = 15;        // ellipsoid semi-axes (mm)
hilum_r = 20; hilum_y = -38;   // sphere cutting the hilum, centre (0, hilum_y, 0)
fillet_r = 5;                  // rounds the rim of the hilum cut
// size_factor scales all three sizes (the same grading, finer or coarser): generate_meshes.sh
// makes the resampled kidneys of issue #6 with `gmsh -setnumber size_factor F`; 1 is kidney.msh.
DefineConstant[ size_factor = 1 ];
size_surface = 3.3 * size_factor;  // element size on the surface (mm)
size_inside = 6 * size_factor;     // element size deeper than grade_depth (mm)
grade_depth = 4 * size_factor;     // depth over which the size grows (mm)

Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {a, b, c}} { Volume{1}; }
Sphere(2) = {0, hilum_y, 0, hilum_r};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
// Curve 4 is the intersection of the ellipsoid and the sphere (the rim of the hilum).
bean() = Fillet{3}{4}{fillet_r};

Field[1] = Distance;
Field[1].SurfacesList = {Surface{:}};
Field[1].NumPointsPerCurve = 60;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = size_surface;
Field[2].SizeMax = size_inside;
Field[2].DistMin = 0;
Field[2].DistMax = grade_depth;
Field[3] = MathEval;
Field[3].F = Sprintf("%g", size_surface);
Field[4] = Restrict;
Field[4].InField = 3;
Field[4].SurfacesList = {Surface{:}};
Field[5] = Min;
Field[5].FieldsList = {2, 4};
Background Field = 5;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;

Mesh.Algorithm = 6;     // Frontal-Delaunay surfaces
Mesh.Algorithm3D = 1;   // Delaunay volume
Mesh.Optimize = 1;
Mesh.MshFileVersion = 4.1;
Mesh.Binary = 0;

Physical Surface("surface", 1) = {Surface{:}};
Physical Volume("kidney", 2) = {Volume{:}};
