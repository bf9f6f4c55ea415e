// Editing a run file behind debrislab's back, as a newer version or a hand with h5py would: for the tests of
// what the readers make of parameters they do not know, and of run files written before an attribute existed.
#pragma once

#include <hdf5.h>

#include <string>

namespace debrislab::test {

/// Adds the scalar float64 dataset /parameters/<name> = `value` to the run file at `path`; false when the
/// file cannot be opened or the dataset made.
inline bool add_run_parameter(const std::string& path, const std::string& name, double value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return false;
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t dataset = H5Dcreate2(file, ("/parameters/" + name).c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT);
  const bool written =
      dataset >= 0 && H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) >= 0;
  if (dataset >= 0) H5Dclose(dataset);
  H5Sclose(space);
  return H5Fclose(file) >= 0 && written;
}

/// Deletes the attribute `name` of the run file's root, as a run file written before it existed lacks it;
/// false when the file cannot be opened or the attribute deleted.
inline bool delete_root_attribute(const std::string& path, const std::string& name) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return false;
  const bool deleted = H5Adelete(file, name.c_str()) >= 0;
  return H5Fclose(file) >= 0 && deleted;
}

/// Sets the text attribute `name` of the run file's root to `value` (a fixed-length string), as another
/// version of debrislab would have written it; false when the file cannot be opened or the attribute written.
inline bool set_root_text_attribute(const std::string& path, const std::string& name,
                                    const std::string& value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return false;
  if (H5Aexists(file, name.c_str()) > 0) H5Adelete(file, name.c_str());
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = H5Acreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  const bool written = attribute >= 0 && H5Awrite(attribute, type, value.c_str()) >= 0;
  if (attribute >= 0) H5Aclose(attribute);
  H5Sclose(space);
  H5Tclose(type);
  return H5Fclose(file) >= 0 && written;
}

}  // namespace debrislab::test
