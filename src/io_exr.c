/* io_exr.c: OpenEXR output and input through OpenEXRCore, the C API of OpenEXR. */
#include <errno.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openexr.h>

#include "io_exr.h"
#include "pool.h"

/* zlib level of the ZIP chunks: 3 (the fastest of zlib's lazy-free levels
 * with the longest matches) writes about a fifth faster than zlib's default
 * 6 for files about 2% larger; any level reads the same. */
#define EXR_ZIP_LEVEL 3
/* Scanline chunks compressed per round of the thread team, per thread
 * (bounds the compressed data held before it is written). */
#define EXR_CHUNKS_PER_THREAD 8

/* One EXR channel penumbra writes: its name, the image channel and component
 * it comes from. Names follow OpenEXR's conventions: R G B for colour, Z for
 * depth, "layer.channel" for the channels of a layer. */
typedef struct exr_slot {
	const char *name;
	unsigned channel;
	int component;
	exr_perceptual_treatment_t percept;
} exr_slot;

static const exr_slot exr_slots[] = {
	{ "R", IMG_RGB, 0, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "G", IMG_RGB, 1, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "B", IMG_RGB, 2, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "V", IMG_VIS, 0, EXR_PERCEPTUALLY_LINEAR },
	{ "albedo.R", IMG_ALBEDO, 0, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "albedo.G", IMG_ALBEDO, 1, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "albedo.B", IMG_ALBEDO, 2, EXR_PERCEPTUALLY_LOGARITHMIC },
	{ "N.X", IMG_NORMAL, 0, EXR_PERCEPTUALLY_LINEAR },
	{ "N.Y", IMG_NORMAL, 1, EXR_PERCEPTUALLY_LINEAR },
	{ "N.Z", IMG_NORMAL, 2, EXR_PERCEPTUALLY_LINEAR },
	{ "Z", IMG_DEPTH, 0, EXR_PERCEPTUALLY_LINEAR },
};
#define EXR_NSLOTS (sizeof exr_slots / sizeof exr_slots[0])

/* What the callbacks of one context share: the output file and the first
 * error (the lock guards msg: chunks are compressed in several threads). */
typedef struct exr_link {
	int fd;
	int write_errno;
	pthread_mutex_t lock;
	char msg[256];
} exr_link;

/* Keeps the first message OpenEXRCore reports for a context. */
static void exr_note_error(exr_const_context_t ctx, exr_result_t code, const char *msg)
{
	void *ud = NULL;
	if (!ctx || exr_get_user_data(ctx, &ud) != EXR_ERR_SUCCESS || !ud)
		return;
	exr_link *l = ud;
	pthread_mutex_lock(&l->lock);
	if (!l->msg[0])
		snprintf(l->msg, sizeof l->msg, "%s", msg ? msg : exr_get_default_error_message(code));
	pthread_mutex_unlock(&l->lock);
}

/* Writes sz bytes at offset to the output file, as pwrite does, retrying short writes. */
static int64_t exr_sink_write(exr_const_context_t ctx, void *ud, const void *buf, uint64_t sz,
			      uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
	exr_link *l = ud;
	const char *p = buf;
	uint64_t done = 0;
	while (done < sz) {
		ssize_t n = pwrite(l->fd, p + done, sz - done, (off_t)(offset + done));
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0) {
			l->write_errno = n < 0 ? errno : EIO;
			return -1;
		}
		done += (uint64_t)n;
	}
	return (int64_t)done;
}

/* Formats the error of a failed OpenEXRCore call into err; returns -1. */
static int exr_fail(const exr_link *l, exr_result_t rv, char *err, size_t errlen)
{
	if (l->write_errno)
		snprintf(err, errlen, "%s", strerror(l->write_errno));
	else if (l->msg[0])
		snprintf(err, errlen, "%s", l->msg);
	else
		snprintf(err, errlen, "%s", exr_get_default_error_message(rv));
	return -1;
}

/* A context initializer whose callbacks report to l, with penumbra's size limits. */
static exr_context_initializer_t exr_initializer(exr_link *l)
{
	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	init.error_handler_fn = exr_note_error;
	init.user_data = l;
	init.max_image_width = IMG_MAX_SIDE;
	init.max_image_height = IMG_MAX_SIDE;
	init.max_tile_width = IMG_MAX_SIDE;
	init.max_tile_height = IMG_MAX_SIDE;
	return init;
}

/* Declares the part: size, ZIP compression (EXR_ZIP_LEVEL) and the channels im holds. */
static exr_result_t exr_define_part(exr_context_t ctx, const img *im, exr_pixel_type_t type)
{
	int part;
	exr_result_t rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_initialize_required_attr_simple(ctx, part, im->width, im->height,
							 EXR_COMPRESSION_ZIP);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_set_zip_compression_level(ctx, part, EXR_ZIP_LEVEL);
	for (size_t i = 0; i < EXR_NSLOTS && rv == EXR_ERR_SUCCESS; i++)
		if (im->channels & exr_slots[i].channel)
			rv = exr_add_channel(ctx, part, exr_slots[i].name, type, exr_slots[i].percept,
					     1, 1);
	return rv;
}

/* The slot of an EXR channel name, NULL when penumbra does not write it. */
static const exr_slot *exr_find_slot(const char *name)
{
	for (size_t i = 0; i < EXR_NSLOTS; i++)
		if (strcmp(exr_slots[i].name, name) == 0)
			return &exr_slots[i];
	return NULL;
}

/* Points the encoder's channels at the rows of im the chunk covers. */
static void exr_point_encoder(exr_encode_pipeline_t *enc, const img *im)
{
	for (int c = 0; c < enc->channel_count; c++) {
		exr_coding_channel_info_t *ch = &enc->channels[c];
		const exr_slot *s = exr_find_slot(ch->channel_name);
		int ncomp = img_channel_components(s->channel);
		const float *base = img_channel_data(im, s->channel);
		size_t first = (size_t)enc->chunk.start_y * (size_t)im->width * (size_t)ncomp;
		ch->encode_from_ptr = (const uint8_t *)(base + first + s->component);
		ch->user_pixel_stride = (int32_t)(ncomp * sizeof(float));
		ch->user_line_stride = (int32_t)((size_t)im->width * ncomp * sizeof(float));
		ch->user_bytes_per_element = sizeof(float);
		ch->user_data_type = EXR_PIXEL_FLOAT;
	}
}

/* One scanline chunk: where it lies, then its compressed bytes. */
typedef struct exr_chunk {
	exr_chunk_info_t info;
	void *data;
	size_t size, cap;
	exr_result_t rv;
} exr_chunk;

/* A thread's encoder, set up on its first chunk. */
typedef struct exr_encoder {
	exr_encode_pipeline_t enc;
	bool started;
} exr_encoder;

/* What the chunk jobs of one round share. */
typedef struct exr_round {
	exr_const_context_t ctx;
	const img *im;
	exr_chunk *chunks;
	exr_encoder *enc; /* one per thread */
} exr_round;

/* The encoder's last stage: keeps the compressed chunk for the ordered write. */
static exr_result_t exr_keep_chunk(exr_encode_pipeline_t *enc)
{
	exr_chunk *c = enc->encoding_user_data;
	if (enc->compressed_bytes > c->cap) {
		void *p = realloc(c->data, enc->compressed_bytes);
		if (!p)
			return EXR_ERR_OUT_OF_MEMORY;
		c->data = p, c->cap = enc->compressed_bytes;
	}
	if (enc->compressed_bytes)
		memcpy(c->data, enc->compressed_buffer, enc->compressed_bytes);
	c->size = enc->compressed_bytes;
	return EXR_ERR_SUCCESS;
}

/* Packs and compresses chunk job of the round on the thread's own encoder. */
static int exr_encode_job(void *arg, int thread, size_t job)
{
	exr_round *r = arg;
	exr_chunk *c = &r->chunks[job];
	exr_encoder *e = &r->enc[thread];
	exr_result_t rv = e->started ? exr_encoding_update(r->ctx, 0, &c->info, &e->enc)
				     : exr_encoding_initialize(r->ctx, 0, &c->info, &e->enc);
	if (rv == EXR_ERR_SUCCESS) {
		exr_point_encoder(&e->enc, r->im);
		if (!e->started)
			rv = exr_encoding_choose_default_routines(r->ctx, 0, &e->enc);
		e->started = true;
	}
	if (rv == EXR_ERR_SUCCESS) {
		e->enc.yield_until_ready_fn = NULL;
		e->enc.write_fn = exr_keep_chunk;
		e->enc.encoding_user_data = c;
		rv = exr_encoding_run(r->ctx, 0, &e->enc);
	}
	c->rv = rv;
	return rv != EXR_ERR_SUCCESS;
}

/* Compresses the chunks from first_y on, n of them (lines each) in nthreads
 * threads, then writes them in order. */
static exr_result_t exr_write_round(exr_context_t ctx, exr_round *r, int first_y, int lines, int n, int nthreads)
{
	exr_result_t rv = EXR_ERR_SUCCESS;
	for (int i = 0; i < n && rv == EXR_ERR_SUCCESS; i++)
		rv = exr_write_scanline_chunk_info(ctx, 0, first_y + i * lines, &r->chunks[i].info);
	if (rv != EXR_ERR_SUCCESS)
		return rv;
	pool_run(nthreads < n ? nthreads : n, (size_t)n, exr_encode_job, r);
	for (int i = 0; i < n && rv == EXR_ERR_SUCCESS; i++) {
		rv = r->chunks[i].rv;
		if (rv == EXR_ERR_SUCCESS)
			rv = exr_write_scanline_chunk(ctx, 0, first_y + i * lines, r->chunks[i].data,
						      r->chunks[i].size);
	}
	return rv;
}

/* Encodes and writes every scanline chunk of im, top to bottom, compressing
 * up to nthreads chunks at once (the bytes do not depend on nthreads). */
static exr_result_t exr_write_chunks(exr_context_t ctx, const img *im, int nthreads)
{
	int32_t lines;
	exr_result_t rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
	if (rv != EXR_ERR_SUCCESS || lines < 1)
		return rv != EXR_ERR_SUCCESS ? rv : EXR_ERR_INVALID_ARGUMENT;
	int total = (int)(((int64_t)im->height + lines - 1) / lines);
	nthreads = nthreads < 1 ? 1 : nthreads > total ? total : nthreads;
	int per_round = EXR_CHUNKS_PER_THREAD * nthreads;
	per_round = per_round < total ? per_round : total;
	exr_round r = { ctx, im, calloc((size_t)per_round, sizeof *r.chunks), calloc((size_t)nthreads, sizeof *r.enc) };
	if (!r.chunks || !r.enc)
		rv = EXR_ERR_OUT_OF_MEMORY;
	for (int c = 0; c < total && rv == EXR_ERR_SUCCESS; c += per_round) {
		for (int i = 0; i < per_round; i++)
			r.chunks[i].rv = EXR_ERR_UNKNOWN; /* a job not run (the team stopped) */
		int n = total - c < per_round ? total - c : per_round;
		rv = exr_write_round(ctx, &r, c * lines, lines, n, nthreads);
	}
	for (int t = 0; r.enc && t < nthreads; t++)
		if (r.enc[t].started)
			exr_encoding_destroy(ctx, &r.enc[t].enc);
	for (int i = 0; r.chunks && i < per_round; i++)
		free(r.chunks[i].data);
	free(r.chunks);
	free(r.enc);
	return rv;
}

/* Writes im as EXR to fd; see io_exr.h. */
int io_exr_write(const img *im, int fd, const img_write_opts *o, char *err, size_t errlen)
{
	exr_link link = { .fd = fd, .lock = PTHREAD_MUTEX_INITIALIZER };
	exr_context_initializer_t init = exr_initializer(&link);
	init.write_fn = exr_sink_write;
	exr_context_t ctx = NULL;
	exr_result_t rv = exr_start_write(&ctx, "output.exr", EXR_WRITE_FILE_DIRECTLY, &init);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_define_part(ctx, im, o && o->half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_write_header(ctx);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_write_chunks(ctx, im, o ? o->threads : 1);
	exr_result_t fin = exr_finish(&ctx);
	if (rv == EXR_ERR_SUCCESS)
		rv = fin;
	if (rv == EXR_ERR_SUCCESS && link.write_errno)
		rv = EXR_ERR_WRITE_IO;
	return rv == EXR_ERR_SUCCESS ? 0 : exr_fail(&link, rv, err, errlen);
}

/* Where one channel of the file goes in the image being read: component comp
 * of the ncomp-float pixels of base; base NULL when the channel is skipped. */
typedef struct exr_dest {
	float *base;
	int ncomp, comp;
} exr_dest;

/* What reading one file needs: its context, size, channels and their destinations. */
typedef struct exr_reader {
	exr_context_t ctx;
	exr_link link;
	exr_attr_box2i_t window;
	const exr_attr_chlist_t *chans;
	unsigned channels;  /* of the image to build */
	int picked[3];      /* file channel indices becoming R G B */
	int grey;           /* 1 when picked[0] alone becomes R = G = B */
	exr_dest *dest;     /* one per file channel */
	img *im;
} exr_reader;

/* Index of a channel of the file by name, or -1. */
static int exr_channel_index(const exr_reader *r, const char *name)
{
	for (int i = 0; i < r->chans->num_channels; i++)
		if (strcmp(r->chans->entries[i].name.str, name) == 0)
			return i;
	return -1;
}

/* Finds prefix+s[0..2] (a layer's three channels) in the file; true when all exist. */
static bool exr_find_triple(const exr_reader *r, const char *prefix, const char *const s[3],
			    int idx[3])
{
	char name[256];
	for (int k = 0; k < 3; k++) {
		snprintf(name, sizeof name, "%s%s", prefix, s[k]);
		idx[k] = exr_channel_index(r, name);
		if (idx[k] < 0)
			return false;
	}
	return true;
}

/* Lists the channels of the file into buf, comma separated (truncated if long). */
static void exr_list_channels(const exr_reader *r, char *buf, size_t n)
{
	size_t used = 0;
	buf[0] = 0;
	for (int i = 0; i < r->chans->num_channels && used + 1 < n; i++) {
		int w = snprintf(buf + used, n - used, "%s%s", i ? ", " : "",
				 r->chans->entries[i].name.str);
		if (w < 0)
			break;
		used += (size_t)w;
	}
}

/* Chooses the file channels that become RGB: the named channel (grey) or layer,
 * else R G B, else Y (grey); -1 with a message when the file has none of them. */
static int exr_pick_rgb(exr_reader *r, const char *channel, char *err, size_t errlen)
{
	static const char *const rgb[3] = { "R", "G", "B" };
	static const char *const dot_rgb[3] = { ".R", ".G", ".B" }, *const dot_xyz[3] = { ".X", ".Y", ".Z" };
	r->grey = 1;
	if (channel && (r->picked[0] = exr_channel_index(r, channel)) >= 0)
		return 0;
	r->grey = 0;
	if (channel && (exr_find_triple(r, channel, dot_rgb, r->picked) ||
			exr_find_triple(r, channel, dot_xyz, r->picked)))
		return 0;
	if (!channel && exr_find_triple(r, "", rgb, r->picked))
		return 0;
	r->grey = 1;
	if (!channel && (r->picked[0] = exr_channel_index(r, "Y")) >= 0)
		return 0;
	char list[160];
	exr_list_channels(r, list, sizeof list);
	if (channel)
		snprintf(err, errlen, "no channel or layer '%s' (the file has: %s)", channel, list);
	else
		snprintf(err, errlen, "no R, G, B or Y channels (the file has: %s)", list);
	return -1;
}

/* With no channel named: the penumbra channels beyond RGB the file holds. */
static void exr_pick_extras(exr_reader *r)
{
	unsigned seen = 0, partial = 0;
	for (size_t i = 0; i < EXR_NSLOTS; i++) {
		if (exr_slots[i].channel == IMG_RGB)
			continue;
		if (exr_channel_index(r, exr_slots[i].name) >= 0)
			seen |= exr_slots[i].channel;
		else
			partial |= exr_slots[i].channel;
	}
	r->channels |= seen & ~partial;
}

/* Allocates the image and fills in where each file channel goes. */
static int exr_plan(exr_reader *r, char *err, size_t errlen)
{
	int w = r->window.max.x - r->window.min.x + 1, h = r->window.max.y - r->window.min.y + 1;
	r->im = img_new(w, h, r->channels);
	r->dest = calloc((size_t)r->chans->num_channels, sizeof *r->dest);
	if (!r->im || !r->dest) {
		snprintf(err, errlen, "%s", img_size_ok(w, h) ? "out of memory"
				    : "image size beyond penumbra's limits");
		return -1;
	}
	for (int k = 0; k < (r->grey ? 1 : 3); k++)
		r->dest[r->picked[k]] = (exr_dest){ r->im->rgb, 3, k };
	for (size_t i = 0; i < EXR_NSLOTS; i++) {
		int idx = exr_channel_index(r, exr_slots[i].name);
		unsigned ch = exr_slots[i].channel;
		if (ch != IMG_RGB && (r->channels & ch) && idx >= 0)
			r->dest[idx] = (exr_dest){ img_channel_data(r->im, ch),
						   img_channel_components(ch), exr_slots[i].component };
	}
	for (int i = 0; i < r->chans->num_channels; i++)
		if (r->dest[i].base && (r->chans->entries[i].x_sampling != 1 ||
					r->chans->entries[i].y_sampling != 1)) {
			snprintf(err, errlen, "channel %s is subsampled, which penumbra does not read",
				 r->chans->entries[i].name.str);
			return -1;
		}
	return 0;
}

/* Points the decoder's channels at the image rows the chunk covers. */
static int exr_point_decoder(exr_reader *r, exr_decode_pipeline_t *dec)
{
	size_t width = (size_t)r->im->width;
	size_t row = (size_t)(dec->chunk.start_y - r->window.min.y);
	if (dec->channel_count != r->chans->num_channels)
		return -1;
	for (int c = 0; c < dec->channel_count; c++) {
		exr_coding_channel_info_t *ch = &dec->channels[c];
		const exr_dest *d = &r->dest[c];
		if (strcmp(ch->channel_name, r->chans->entries[c].name.str) != 0)
			return -1;
		ch->decode_to_ptr = d->base ? (uint8_t *)(d->base + row * width * d->ncomp + d->comp) : NULL;
		ch->user_pixel_stride = (int32_t)(d->ncomp * sizeof(float));
		ch->user_line_stride = (int32_t)(width * d->ncomp * sizeof(float));
		ch->user_bytes_per_element = sizeof(float);
		ch->user_data_type = EXR_PIXEL_FLOAT;
	}
	return 0;
}

/* Reads and decodes every scanline chunk of the file into the image. */
static exr_result_t exr_read_chunks(exr_reader *r)
{
	int32_t lines;
	exr_result_t rv = exr_get_scanlines_per_chunk(r->ctx, 0, &lines);
	exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
	bool started = false;
	if (rv == EXR_ERR_SUCCESS && lines < 1)
		rv = EXR_ERR_INVALID_ATTR;
	for (int64_t y = r->window.min.y; y <= r->window.max.y && rv == EXR_ERR_SUCCESS; y += lines) {
		exr_chunk_info_t cinfo;
		rv = exr_read_scanline_chunk_info(r->ctx, 0, (int)y, &cinfo);
		if (rv != EXR_ERR_SUCCESS)
			break;
		rv = started ? exr_decoding_update(r->ctx, 0, &cinfo, &dec)
			     : exr_decoding_initialize(r->ctx, 0, &cinfo, &dec);
		if (rv != EXR_ERR_SUCCESS)
			break;
		if (exr_point_decoder(r, &dec) != 0)
			rv = EXR_ERR_CORRUPT_CHUNK;
		else if (!started)
			rv = exr_decoding_choose_default_routines(r->ctx, 0, &dec);
		started = true;
		if (rv == EXR_ERR_SUCCESS)
			rv = exr_decoding_run(r->ctx, 0, &dec);
	}
	if (started)
		exr_decoding_destroy(r->ctx, &dec);
	return rv;
}

/* Copies the red component to green and blue (a grey image from one channel). */
static void exr_spread_grey(img *im)
{
	size_t n = (size_t)im->width * (size_t)im->height;
	for (size_t i = 0; i < n; i++)
		im->rgb[3 * i + 1] = im->rgb[3 * i + 2] = im->rgb[3 * i];
}

/* Opens the file and checks it is a flat scanline image of a size penumbra reads. */
static int exr_open(exr_reader *r, const char *path, char *err, size_t errlen)
{
	exr_context_initializer_t init = exr_initializer(&r->link);
	exr_storage_t storage;
	exr_result_t rv = exr_start_read(&r->ctx, path, &init);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_get_storage(r->ctx, 0, &storage);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_get_data_window(r->ctx, 0, &r->window);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_get_channels(r->ctx, 0, &r->chans);
	if (rv != EXR_ERR_SUCCESS)
		return exr_fail(&r->link, rv, err, errlen);
	if (storage != EXR_STORAGE_SCANLINE) {
		snprintf(err, errlen, "a %s EXR, which penumbra does not read (only flat scanline images)",
			 storage == EXR_STORAGE_TILED ? "tiled" : "deep");
		return -1;
	}
	int64_t w = (int64_t)r->window.max.x - r->window.min.x + 1;
	int64_t h = (int64_t)r->window.max.y - r->window.min.y + 1;
	if (w < 1 || h < 1 || w > IMG_MAX_SIDE || h > IMG_MAX_SIDE || !img_size_ok((int)w, (int)h)) {
		snprintf(err, errlen, "image size %lldx%lld beyond penumbra's limits",
			 (long long)w, (long long)h);
		return -1;
	}
	return 0;
}

/* Reads an EXR file; see io_exr.h. */
img *io_exr_read(const char *path, const char *channel, char *err, size_t errlen)
{
	exr_reader r = { .link = { .lock = PTHREAD_MUTEX_INITIALIZER }, .channels = IMG_RGB };
	int ok = exr_open(&r, path, err, errlen) == 0 && exr_pick_rgb(&r, channel, err, errlen) == 0;
	if (ok && !channel)
		exr_pick_extras(&r);
	ok = ok && exr_plan(&r, err, errlen) == 0;
	if (ok) {
		exr_result_t rv = exr_read_chunks(&r);
		if (rv != EXR_ERR_SUCCESS)
			ok = exr_fail(&r.link, rv, err, errlen) == 0;
	}
	if (ok && r.grey)
		exr_spread_grey(r.im);
	if (r.ctx)
		exr_finish(&r.ctx);
	free(r.dest);
	if (!ok) {
		img_free(r.im);
		return NULL;
	}
	return r.im;
}
