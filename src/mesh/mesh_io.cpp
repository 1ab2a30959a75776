#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/common/atomic_file.h"

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cctype>
#include <stdexcept>

namespace deformable_gf {

TriangleMesh read_mesh(const std::string& path, double scale) {
  // OFF through CGAL's reader: coordinates in double precision (assimp's are float32) and
  // the file's vertex order, which semi-regular meshes from gf_remesh rely on.
  std::string ext = path.substr(path.find_last_of('.') + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "off") {
    TriangleMesh mesh = read_off(path);
    if (mesh.num_faces() == 0) throw std::runtime_error("mesh file '" + path + "' contains no triangles");
    mesh.vertices *= scale;
    return mesh;
  }
  Assimp::Importer importer;
  // Drop attributes that would stop coincident positions from being merged.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS |
                                                          aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS |
                                                          aiComponent_TEXCOORDS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                aiProcess_PreTransformVertices);
  if (!scene || !scene->HasMeshes())
    throw std::runtime_error("cannot read mesh file '" + path + "': " +
                             (scene ? std::string("it contains no mesh")
                                    : std::string(importer.GetErrorString())));
  int nv = 0, nf = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    nv += scene->mMeshes[m]->mNumVertices;
    nf += scene->mMeshes[m]->mNumFaces;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(3, nv);
  mesh.faces.resize(3, nf);
  int vo = 0, fo = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      mesh.vertices.col(vo + v) << am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z;
    int kept = 0;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      if (am->mFaces[f].mNumIndices != 3) continue;  // points and lines are not surface
      for (int k = 0; k < 3; ++k) mesh.faces(k, fo + kept) = vo + am->mFaces[f].mIndices[k];
      ++kept;
    }
    vo += am->mNumVertices;
    fo += kept;
  }
  mesh.faces.conservativeResize(3, fo);
  if (fo == 0) throw std::runtime_error("mesh file '" + path + "' contains no triangles");
  mesh.vertices *= scale;
  return mesh;
}

void write_mesh(const std::string& path, const TriangleMesh& mesh) {
  std::string ext = path.substr(path.find_last_of('.') + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string format;
  if (ext == "obj") format = "objnomtl";
  else if (ext == "ply") format = "ply";
  else if (ext == "stl") format = "stl";
  else
    throw std::runtime_error("cannot write mesh file '" + path + "': extension '." + ext +
                             "' not supported for writing (use .obj, .ply or .stl)");

  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMaterials = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mRootNode->mNumMeshes = 1;
  aiMesh* am = scene.mMeshes[0];
  am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  am->mNumVertices = mesh.num_vertices();
  am->mVertices = new aiVector3D[am->mNumVertices];
  for (int v = 0; v < mesh.num_vertices(); ++v)
    am->mVertices[v] = aiVector3D(static_cast<ai_real>(mesh.vertices(0, v)),
                                  static_cast<ai_real>(mesh.vertices(1, v)),
                                  static_cast<ai_real>(mesh.vertices(2, v)));
  am->mNumFaces = mesh.num_faces();
  am->mFaces = new aiFace[am->mNumFaces];
  for (int f = 0; f < mesh.num_faces(); ++f) {
    am->mFaces[f].mNumIndices = 3;
    am->mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) am->mFaces[f].mIndices[k] = mesh.faces(k, f);
  }
  write_atomically(path, [&](const std::string& tmp) {
    Assimp::Exporter exporter;
    if (exporter.Export(&scene, format, tmp) != AI_SUCCESS)
      throw std::runtime_error("cannot write mesh file '" + path + "': " + exporter.GetErrorString());
  });
}

}  // namespace deformable_gf
