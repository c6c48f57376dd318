/* libhdf5 1.10.8 (Debian): H5Awrite on an attribute re-created with a larger type overflows
   a heap buffer (memcpy in H5O__attr_write, reached from H5O__msg_iterate_real) when an
   attribute of the same name on another object keeps the old, smaller type: the write
   copies the new size into the other attribute's buffer. Found by the run_file fuzzer
   (attribute_write_after_remade_with_other_size.input beside this file: replace
   /prerun@converged, a uint8 like /@converged, by an int64, then write a double to it).
   cc attribute_write_after_remade_with_other_size.c -fsanitize=address \
     -I/usr/include/hdf5/serial -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5 &&
     ./a.out COPY_OF_tests/fuzz/run_files/group.h5 */
#include <hdf5.h>
#include <stdio.h>
int main(int argc, char** argv) {
    if (argc < 2) return 2;
    hid_t f = H5Fopen(argv[1], H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete_by_name(f, "/prerun", "converged", H5P_DEFAULT);
    hid_t t = H5Tcopy(H5T_NATIVE_INT64), s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(f, "/prerun", "converged", t, s, H5P_DEFAULT, H5P_DEFAULT,
                                H5P_DEFAULT);
    H5Aclose(a); H5Sclose(s); H5Tclose(t);
    hid_t b = H5Aopen_by_name(f, "/prerun", "converged", H5P_DEFAULT, H5P_DEFAULT);
    double v = 1.0;
    printf("writing\n"); fflush(stdout);
    herr_t r = H5Awrite(b, H5T_NATIVE_DOUBLE, &v);
    printf("H5Awrite: %d\n", (int)r);
    H5Aclose(b); H5Fclose(f);
    return 0;
}
