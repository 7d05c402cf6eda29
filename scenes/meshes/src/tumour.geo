// Tumour of the paper's scene: a sphere (paper: 206 points / 583 tetrahedra) of radius 9 mm whose
// centre lies on the kidney's convex upper (+z) surface, so half of it is embedded in the kidney and
// its top is pressed by the tool from +z. Coordinates in millimetres, in the kidney's frame.
//
// Centre (25, 5, 13.12): on the kidney ellipsoid x^2/55^2 + y^2/30^2 + z^2/15^2 = 1,
// z = 15 * sqrt(1 - (25/55)^2 - (5/30)^2) = 13.125; away from the hilum (-y side) and from the poles
// of the ellipsoid's parametrisation (x = y = 0).
//
// Sizing: 2.7 mm on the surface growing linearly to 5.4 mm at the centre (coarser inside, like the
// kidney, to get the paper's ~2.8 tetrahedra per point).
SetFactory("OpenCASCADE");
General.NumThreads = 1;
Mesh.RandomSeed = 1;

cx = 25; cy = 5; cz = 13.12; r = 9;
// size_factor scales both sizes: the resampled tumours that go with the resampled kidneys
// (issue #6, generate_meshes.sh: `gmsh -setnumber size_factor F`); 1 is tumour.msh.
DefineConstant[ size_factor = 1 ];
size_surface = 2.7 * size_factor; size_centre = 5.4 * size_factor;

Sphere(1) = {cx, cy, cz, r};
Field[1] = MathEval;
Field[1].F = Sprintf("%g + (%g) * (1 - Sqrt((x - (%g))^2 + (y - (%g))^2 + (z - (%g))^2) / %g)",
                     size_surface, size_centre - size_surface, cx, cy, cz, r);
Background Field = 1;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;

Mesh.Algorithm = 6;
Mesh.Algorithm3D = 1;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 4.1;
Mesh.Binary = 0;

Physical Surface("surface", 1) = {Surface{:}};
Physical Volume("tumour", 2) = {Volume{:}};
