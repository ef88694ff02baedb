/* io_exr.h: OpenEXR output and input through OpenEXR's C API, OpenEXRCore [io_exr_]. */
#ifndef PENUMBRA_IO_EXR_H
#define PENUMBRA_IO_EXR_H

#include <stddef.h>

#include "image.h"

/* Writes im as a scanline, ZIP-compressed EXR to the open file fd (from its start):
 * R G B always, then V, albedo.R/G/B, N.X/Y/Z and Z for the channels im holds;
 * 32-bit floats, or halves with o->half. Chunks are compressed in o->threads
 * threads; the bytes do not depend on their number. 0, or -1 with a message in err. */
int io_exr_write(const img *im, int fd, const img_write_opts *o, char *err, size_t errlen);

/* Reads the first part of a scanline EXR file. With channel NULL: R G B (or Y
 * as grey when there is no colour) and every penumbra channel present. With a
 * channel name: that channel as a grey RGB image, or for a layer name
 * (albedo, N) its three channels as RGB. NULL with a message in err. */
img *io_exr_read(const char *path, const char *channel, char *err, size_t errlen);

#endif
