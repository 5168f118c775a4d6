#include "core/io/cloud_io.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace posetriage::core {

namespace {

enum class CloudFormat { ply, pcd };

CloudFormat format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".ply") return CloudFormat::ply;
  if (ext == ".pcd") return CloudFormat::pcd;
  throw InputError(path, "unsupported point cloud format '" + ext + "' (expected .ply or .pcd)");
}

// PCL reports its own failures on the console; ours carry the file name instead.
void quiet_pcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

}  // namespace

PointCloud read_point_cloud(const std::string& path) {
  const CloudFormat format = format_of(path);
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such point cloud file");
  quiet_pcl();
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  const int status = format == CloudFormat::ply ? pcl::io::loadPLYFile(path, pcl_cloud)
                                                : pcl::io::loadPCDFile(path, pcl_cloud);
  if (status < 0) throw InputError(path, "cannot parse point cloud (malformed or truncated file)");
  PointCloud cloud;
  cloud.points.reserve(pcl_cloud.size());
  for (const auto& p : pcl_cloud.points) cloud.points.emplace_back(p.x, p.y, p.z);
  return cloud;
}

void write_point_cloud(const std::string& path, const PointCloud& cloud, bool ascii) {
  const CloudFormat format = format_of(path);
  quiet_pcl();
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  pcl_cloud.reserve(cloud.size());
  bool dense = true;
  for (const auto& p : cloud.points) {
    pcl_cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                      static_cast<float>(p.z())));
    dense = dense && p.allFinite();
  }
  pcl_cloud.width = static_cast<std::uint32_t>(cloud.size());
  pcl_cloud.height = 1;
  pcl_cloud.is_dense = dense;

  // Write beside the target, then rename: readers never see a partial file.
  const std::string partial = path + ".partial";
  const int status = format == CloudFormat::ply
                         ? pcl::io::savePLYFile(partial, pcl_cloud, !ascii)
                         : pcl::io::savePCDFile(partial, pcl_cloud, !ascii);
  std::error_code ec;
  if (status < 0) {
    std::filesystem::remove(partial, ec);
    throw InputError(path, "cannot write point cloud");
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::filesystem::remove(partial, ec);
    throw InputError(path, "cannot move point cloud into place: " + ec.message());
  }
}

bool ply_has_faces(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return false;
  // Header lines until end_header; a face element with a non-zero count means a mesh.
  while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
    std::istringstream words(line);
    std::string keyword, element;
    long count = 0;
    if (words >> keyword >> element >> count && keyword == "element" && element == "face") {
      return count > 0;
    }
  }
  return false;
}

}  // namespace posetriage::core
