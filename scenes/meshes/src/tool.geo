// Tool of the paper's scene: a sphere (paper: 54 points / 164 tetrahedra) of radius 5 mm centred at
// the origin of its own file (coordinates in millimetres); the scene places it.
//
// A sphere this small meshed with a uniform size gets (almost) no interior nodes; 13 embedded points
// (the centre and the 12 vertices of an icosahedron of radius 2.5 mm) give the paper's counts.
SetFactory("OpenCASCADE");
General.NumThreads = 1;
Mesh.RandomSeed = 1;

r = 5;            // tool radius (mm); all surface nodes lie on it
size = 3.6;       // element size (mm)
r_inner = 2.5;    // radius of the embedded icosahedron (mm)

Sphere(1) = {0, 0, 0, r};
pts() = {};
p = newp; Point(p) = {0, 0, 0, size}; pts() += p;
g = (1 + Sqrt(5)) / 2;
s = r_inner / Sqrt(1 + g * g);
For i In {-1:1:2}
  For j In {-1:1:2}
    p = newp; Point(p) = {0, i * s, j * g * s, size}; pts() += p;
    p = newp; Point(p) = {i * s, j * g * s, 0, size}; pts() += p;
    p = newp; Point(p) = {j * g * s, 0, i * s, size}; pts() += p;
  EndFor
EndFor
Point{pts()} In Volume{1};

Mesh.MeshSizeMin = size;
Mesh.MeshSizeMax = size;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 6;
Mesh.Algorithm3D = 1;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 4.1;
Mesh.Binary = 0;

Physical Surface("surface", 1) = {Surface{:}};
Physical Volume("tool", 2) = {1};
