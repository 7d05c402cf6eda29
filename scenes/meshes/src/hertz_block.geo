// The Hertz validation block (issue #6, scenes/hertz_block.pbtxt): 200 x 200 x 100 mm, top face
// z = 0 (coordinates in millimetres), the tool touching at the origin. Big against the largest
// contact radius a = sqrt(R d) = 3.2 mm (R = 10 mm, d = 1 mm), so that it acts as a half-space:
// a block bonded at its base at thickness h is stiffer than Hertz by ~1 + 1.04 a/h for nu = 0.45
// (Dimitriadis et al. 2002, Biophys. J. 82, Eq. 11), +3 % at a/h = 0.032.
//
// Sizing: h0 at the contact point growing linearly with the distance r from it, h = h0 + g r up
// to r1, then faster (g2) up to hmax: fine under the contact (the smallest contact radius is 1 mm,
// at d = 0.1 mm), coarse far away, so the block's size costs only a logarithmic number of
// tetrahedra. A node sits exactly at the contact point (embedded). The far field matters too: on
// the same h0 = 0.25 mm, growing at 0.3 instead of 0.1 beyond 8 mm made the force at d = 1 mm
// 3.6 % stiffer (linear tetrahedra at nu = 0.45 lock mildly where they are coarse). Two meshes
// come from this source (generate_meshes.sh): hertz_block.msh (bench: h0 0.1, g 0.1, r1 6,
// g2 0.3) and hertz_block_test.msh (test: h0 0.25, g 0.1, r1 8, g2 0.3); the defaults below are
// the bench's.
//
// Run through ../../generate_meshes.sh (one thread, fixed seed: byte-identical output).
SetFactory("OpenCASCADE");
General.NumThreads = 1;
Mesh.RandomSeed = 1;

DefineConstant[ h0 = 0.1, g = 0.1, r1 = 6, g2 = 0.3, hmax = 20 ];
half = 100; depth = 100;

Box(1) = {-half, -half, -depth, 2 * half, 2 * half, depth};
top() = Surface In BoundingBox{-half - 1, -half - 1, -1, half + 1, half + 1, 1};
Point(100) = {0, 0, 0, h0};
Point{100} In Surface{top(0)};

Field[1] = Distance;
Field[1].PointsList = {100};
Field[2] = MathEval;
Field[2].F = Sprintf("min(%g + %g * min(F1, %g) + %g * max(F1 - %g, 0), %g)", h0, g, r1, g2, r1, hmax);
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;

Mesh.Algorithm = 6;     // Frontal-Delaunay surfaces
Mesh.Algorithm3D = 1;   // Delaunay volume
Mesh.Optimize = 1;
Mesh.MshFileVersion = 4.1;
Mesh.Binary = 0;

Physical Surface("surface", 1) = {Surface{:}};
Physical Volume("block", 2) = {Volume{:}};
