/*
 * fxd-map - make, inspect and test maps and lenses.
 *
 *   fxd-map [gen] -o view.fxdmap --src WxH | --lens FILE --out WxH [lens, view, map flags]
 *   fxd-map info FILE
 *   fxd-map emit-c NAME FILE -o OUT.c
 *   fxd-map tiles FILE --tile-plan WxH -o OUT
 *   fxd-map render -o fisheye.ppm | --y4m FILE [lens flags] [--mount M]
 *   fxd-map lens write -o LENS [lens flags] [--provenance "KIND text"]
 *   fxd-map lens import CALIB.yml|json -o LENS [--fisheye|--pinhole] [--src WxH] [--fov DEG|fit]
 *   fxd-map lens info LENS
 *   fxd-map detect IMAGE -o LENS [--proj P] [--fov DEG] [--method fast|robust]
 *   fxd-map preview [-o FOOTPRINT] [--scale SCALE] --out WxH [lens, view flags]
 *
 * A thin tool: the geometry is fxd_lens / fxd_view / fxd_layout /
 * fxd_mapgen_* (the lens flags are tools/common/lensargs.c), the image
 * circle fxd_circle_*, the pictures fxd_preview_*, the file formats
 * fxd_map_open, fxd_lensfile_*, fxd_opencv_*, C source fxd_map_emit_c, the
 * scene fxd_scene_render_rgb_mount, the files src/io.
 * What is here is flag handling and reporting.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/circle.h"
#include "fxdewarp/image.h"
#include "fxdewarp/io.h"
#include "fxdewarp/lensfile.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/mesh.h"
#include "fxdewarp/model.h"
#include "fxdewarp/preview.h"
#include "fxdewarp/remap.h"
#include "fxdewarp/status.h"
#include "fxdewarp/tile.h"

#include "common/lensargs.h"
#include "common/pixconv.h"
#include "common/tool.h"
#include "common/viewargs.h"

#define PI 3.14159265358979323846
#define RAD (PI / 180.0)

/* ---- Help ----------------------------------------------------------------- */

static const char help_main[] =
    "Usage: fxd-map [gen] -o MAP --src WxH --out WxH [options]   build a map\n"
    "       fxd-map [gen] -o MAP --lens FILE --out WxH [options] the same, from a lens file\n"
    "       fxd-map info MAP                                     inspect a map\n"
    "       fxd-map emit-c NAME MAP -o OUT.c                     a map as C source\n"
    "       fxd-map tiles MAP --tile-plan WxH -o OUT             add a tile plan\n"
    "       fxd-map render -o IMAGE | --y4m FILE --src WxH [...]  synthetic fisheye input\n"
    "       fxd-map lens write -o LENS [lens flags]              a lens file from flags\n"
    "       fxd-map lens import CALIB.yml -o LENS [...]          a lens file from OpenCV\n"
    "       fxd-map lens info LENS                               inspect a lens file\n"
    "       fxd-map detect IMAGE -o LENS [...]                   a lens file from a frame\n"
    "       fxd-map preview -o IMAGE --out WxH [...]             where a view looks\n"
    "\n"
    "Run 'fxd-map gen --help', 'fxd-map info --help', 'fxd-map emit-c --help',\n"
    "'fxd-map tiles --help',\n"
    "'fxd-map render --help', 'fxd-map lens --help', 'fxd-map detect --help' or\n"
    "'fxd-map preview --help' for the flags of each subcommand. Without a\n"
    "subcommand name, 'gen' is meant.\n"
    "\n"
    "Examples:\n"
    "  fxd-map -o view.fxdmap --src 1920x1920 --fov 180 --out 1280x720 --hfov 90\n"
    "  fxd-map -o mesh.fxdmap --src 1920x1920 --out 1920x1080 --hfov 120 --kind mesh\n"
    "  fxd-map lens import calib.yml -o cam.fxdlens\n"
    "  fxd-map -o cam.fxdmap --lens cam.fxdlens --out 1280x720 --fit 0\n"
    "  fxd-map detect frame.png -o cam.fxdlens --fov 190\n"
    "  fxd-map preview -o where.png --lens cam.fxdlens --frame frame.png --out 1280x720 --quad\n"
    "\n";


static const char help_gen[] =
    "Usage: fxd-map [gen] -o MAP --src WxH --out WxH [options]\n"
    "       fxd-map [gen] -o MAP --lens FILE --out WxH [options]\n"
    "\n"
    "Build a dewarp map from a lens and a view (or a layout of views: --quad,\n"
    "--dual), validate it with the map reader, and write it atomically. A\n"
    "summary goes to stderr, with the share of output pixels that are valid\n"
    "(that see the lens field inside the source frame).\n"
    "\n"
    "  -o, --output MAP     map file to write ('-' for stdout) (required)\n"
    "\n"
    "%s"
    "\n"
    TOOL_VIEW_HELP

    "\n"
    "Map:\n"
    "  --kind KIND          coord (default): fixed-point source coordinates;\n"
    "                       weights: source index plus four stored weights;\n"
    "                       mesh: a source position every 2^s output pixels, which\n"
    "                       the core interpolates, and the valid pixels of each\n"
    "                       row (map format v1.1; a 1080p view takes tens of KB)\n"
    "  --frac N             fraction bits of coordinates, 5..8 (default 8;\n"
    "                       weights kind 5..7, default 7)\n"
    "  --chroma SITING      none (default), jpeg (C420jpeg, centred), mpeg2\n"
    "                       (C420mpeg2, left) or paldv (C420paldv, top-left):\n"
    "                       adds a 4:2:0 chroma plane for Y4M streams of that siting;\n"
    "                       422: a 4:2:2 chroma plane (ceil(W/2) x H, co-sited with\n"
    "                       even luma columns) for YUYV/UYVY cameras and Y4M C422\n"
    "  --format FMT         entry format: auto (default: the smallest that holds\n"
    "                       the source), u16 or u24 (coord kind); vertex format\n"
    "                       auto, s16 or s24 (mesh kind)\n"
    "  --mesh-tolerance PX  mesh kind: use, for each plane, the largest grid step s\n"
    "                       in 2..6 whose worst deviation from the exact mapping\n"
    "                       stays within PX pixels of that plane (default 0.1)\n"
    "  --mesh-step S        mesh kind: use s = S (2..6: a 2^S-pixel grid) instead\n"
    "  --emit-c NAME        write C source holding the map as the array NAME\n"
    "                       (see 'fxd-map emit-c --help') to -o, not a map file\n"
    "  --tile-plan WxH      add a tile plan for WxH output tiles: the source\n"
    "                       rectangle each tile reads, for firmware that remaps a\n"
    "                       frame tile by tile from a small buffer (with chroma: W\n"
    "                       and H even; packed 4:2:2 maps, --chroma 422, have no\n"
    "                       tile plans yet) (see 'fxd-map tiles --help')\n"
    "  -h, --help           this help\n"
    "\n"
    "The map records how it was made (tool, command line, lens, the lens file\n"
    "and its provenance, each view, kind); 'fxd-map info' prints it. A mesh\n"
    "map's summary gives the step chosen, the worst and mean deviation of the\n"
    "interpolated positions, and its size next to the dense coordinate map's.\n"
    "A mesh map has one vertex grid for the whole frame: in a --quad or --dual\n"
    "layout it interpolates across the seams between the cells, where the\n"
    "source position jumps, so no grid step meets a tolerance there; use --kind\n"
    "coord for layouts (a forced --mesh-step builds the map, with a warning).\n"
    "\n"
    "Examples:\n"
    "  fxd-map gen -o view.fxdmap --src 1920x1920 --fov 180 --out 1280x720 --hfov 90\n"
    "  fxd-map -o zoom.fxdmap --src 1920x1080 --proj equisolid --fov 190 \\\n"
    "          --radius 1000 --out 640x480 --view-focal 800 --chroma mpeg2\n"
    "  fxd-map -o cam.fxdmap --lens cam.fxdlens --out 1280x720 --fit 0\n"
    "  fxd-map -o kb.fxdmap --src 1920x1080 --fx 612.4 --fy 611.9 --skew 0.0021 \\\n"
    "          --center 961.2,538.7 --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --fov fit --out 1280x720 --fit 0.5 --fit-cap 70\n"
    "  fxd-map -o ptz.fxdmap --src 960x960 --focal 275 --fov 200 --out 800x450 \\\n"
    "          --pan 45 --tilt -20 --roll 5\n"
    "  fxd-map -o pano.fxdmap --src 640x640 --fov 200 --mount ceiling --view panorama \\\n"
    "          --out 960x210 --azimuth -180,180 --elevation -50,10 --vmap tan\n"
    "  fxd-map -o dual.fxdmap --src 640x640 --fov 200 --mount floor --view panorama \\\n"
    "          --dual --out 960x420 --vmap angle\n"
    "  fxd-map -o eq.fxdmap --src 960x960 --fov 200 --view equirect --out 640x576 \\\n"
    "          --lon -100,100 --lat -90,90\n"
    "  fxd-map -o quad.fxdmap --src 640x640 --fov 200 --mount ceiling --quad \\\n"
    "          --out 800x450 --hfov 90 --tilt -30\n"
    "  fxd-map -o mesh.fxdmap --src 1920x1920 --out 1920x1080 --hfov 120 \\\n"
    "          --kind mesh --chroma jpeg --mesh-tolerance 0.05\n"
    "  fxd-map -o mesh5.fxdmap --src 1920x1920 --out 1920x1080 --kind mesh \\\n"
    "          --mesh-step 5 --format s24\n"
    "  fxd-map -o small.fxdmap --src 256x256 --out 128x96 --kind weights --frac 6 \\\n"
    "          --format u16\n"
    "  fxd-map -o view.c --src 64x48 --out 32x24 --emit-c my_view_map\n"
    "  fxd-map -o tiled.fxdmap --src 1920x1920 --out 1920x1080 --hfov 120 \\\n"
    "          --chroma mpeg2 --tile-plan 64x32\n"
    "  fxd-map -o auto.fxdmap --center auto --frame frame.png --fov 190 --out 1280x720\n"
    "\n";

static const char help_tiles[] =
    "Usage: fxd-map tiles MAP --tile-plan WxH -o OUT\n"
    "\n"
    "Add a tile plan to a map (or replace the one it has) and write the new map\n"
    "atomically. A tile plan cuts the output into WxH tiles (the last column\n"
    "and row may be smaller) and stores, for each tile and each plane, the\n"
    "source rectangle it reads, 2x2 interpolation neighbours included: the\n"
    "tight bounding box. Firmware that processes a frame tile by tile copies\n"
    "that rectangle into a small buffer (DMA into SRAM) and remaps the tile\n"
    "from it with fxd_remap_tile(), getting the bytes of the whole-frame path.\n"
    "The plan's largest rectangle is the buffer size a tile needs. A map with\n"
    "a chroma plane needs even W and H (the chroma tile is W/2 x H/2). A packed\n"
    "4:2:2 map (fxd-map gen --chroma 422) has no tile plans yet: refused, exit 1.\n"
    "Readers that predate tile plans skip them. docs/mapfile.md, \"Tile plans\".\n"
    "\n"
    "  --tile-plan WxH      output tile size (required)\n"
    "  -o, --output OUT     the map to write ('-' for stdout; may be MAP itself)\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-map tiles view.fxdmap --tile-plan 64x32 -o view-tiles.fxdmap\n"
    "\n";

static const char help_info[] =
    "Usage: fxd-map info MAP\n"
    "\n"
    "Validate a map file with the library's reader and print its version,\n"
    "sizes, chroma siting, every section (type, plane, flags, offset, size,\n"
    "width x height, fraction bits F, weight bits n, entry format; for a mesh\n"
    "the grid step s and the vertex grid; for spans the rows, the span list\n"
    "and the valid pixels), each tile plan (tile size, grid, the largest source\n"
    "tile and how much of the source the tiles read per frame) and the\n"
    "provenance text. An invalid map is reported\n"
    "with the library status text and number, and exit code 2.\n"
    "\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-map info view.fxdmap\n"
    "\n";

static const char help_emit_c[] =
    "Usage: fxd-map emit-c NAME MAP -o OUT.c [--note TEXT]\n"
    "\n"
    "Write a map file as C source for a firmware build: a header comment (size,\n"
    "dimensions, planes, provenance text, how to use it), then\n"
    "  const uint8_t NAME[LEN] (aligned to 16 bytes) = { ... };\n"
    "  const size_t NAME_len = LEN;\n"
    "so the map stays in flash and fxd_map_open() validates it where it lies.\n"
    "The map is validated first; an invalid one is refused with exit code 2.\n"
    "\n"
    "  NAME                 C identifier of the array: [A-Za-z_][A-Za-z0-9_]*, not a\n"
    "                       C keyword, not starting with '__' or '_' and a capital\n"
    "  MAP                  the map file ('-' for stdin)\n"
    "  -o, --output OUT.c   the C file to write ('-' for stdout) (required)\n"
    "  --note TEXT          one line put first as a comment, e.g. the command that\n"
    "                       regenerates the file (no newline, no '*/')\n"
    "  -h, --help           this help\n"
    "\n"
    "Examples:\n"
    "  fxd-map emit-c my_view_map view.fxdmap -o my_view_map.c\n"
    "  fxd-map emit-c my_view_map view.fxdmap -o my_view_map.c --note 'make maps'\n"
    "\n";

static const char help_render[] =
    "Usage: fxd-map render [-o IMAGE] [--y4m FILE --frames N --chroma C]\n"
    "                      --src WxH [lens flags] | --lens FILE [--mount M]\n"
    "\n"
    "Render the built-in test scene (a checkerboard room with coloured walls\n"
    "and a numbered floor) through a lens: synthetic fisheye input for\n"
    "fxd-apply. At least one of -o and --y4m is needed.\n"
    "\n"
    "  -o, --output IMAGE   image to write: .png (if built with libpng), .ppm,\n"
    "                       .pgm (gray), '-' for PNM on stdout\n"
    "  --mount M            where the camera is in the room: wall (default: looking\n"
    "                       at the red wall), ceiling (looking down at the floor, the\n"
    "                       red wall at the top of the image) or floor (looking up)\n"
    "                       (e.g. --mount ceiling)\n"
    "  --ss N               supersampling, N x N rays per pixel (1..16, default 3)\n"
    "  --gray               write gray (BT.601 luma Y = (77R+150G+29B+128)>>8)\n"
    "  --y4m FILE           also (or only) write a Y4M stream ('-' for stdout)\n"
    "  --frames N           frames in the stream (default 25); the frames are the\n"
    "                       same picture, each stamped with its number: a 16-bit\n"
    "                       code, most significant bit first, as 4x4 white (1) or\n"
    "                       black (0) blocks along the top-left edge\n"
    "  --chroma C           stream chroma: jpeg (C420jpeg, default), mpeg2\n"
    "                       (C420mpeg2), paldv (C420paldv) or mono (Cmono)\n"
    "\n"
    "%s"
    "  -h, --help           this help\n"
    "\n"
    "Y4M frames are BT.601 video range, 25 fps, progressive, square pixels:\n"
    "  Y = ((66R+129G+25B+128)>>8)+16, U = ((-38R-74G+112B+128)>>8)+128,\n"
    "  V = ((112R-94G-18B+128)>>8)+128, chroma filtered at the tag's sample sites\n"
    "  (jpeg: 2x2 mean; mpeg2: 1-2-1 across columns, mean of two rows; paldv:\n"
    "  1-2-1 both ways), edges replicated.\n"
    "\n"
    "Examples:\n"
    "  fxd-map render -o fisheye.ppm --src 1920x1920 --fov 180\n"
    "  fxd-map render -o ceiling.png --src 640x640 --fov 200 --mount ceiling\n"
    "  fxd-map render -o cam.pgm --lens cam.fxdlens --ss 2 --gray\n"
    "  fxd-map render --y4m clip.y4m --frames 50 --chroma mpeg2 --src 1280x960\n"
    "  fxd-map render -o kb.ppm --src 1920x1080 --fx 612.4 --fy 611.9 --skew 0.0021 \\\n"
    "          --center 961.2,538.7 --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --fov fit --proj equidistant\n"
    "  fxd-map render -o wide.ppm --src 1920x1080 --proj equisolid --fov 190 --radius 1000\n"
    "  fxd-map render -o tele.ppm --src 640x480 --proj rectilinear --focal 500 --fov 90\n"
    "  fxd-map render -o like-cam.ppm --center auto --frame frame.png --fov 190\n"
    "\n";

static const char help_detect[] =
    "Usage: fxd-map detect IMAGE -o LENS [--proj NAME] [--fov DEG] [--method fast|robust]\n"
    "                      [--threshold N]\n"
    "\n"
    "Find the image circle (the bright disc a fisheye lens draws on its sensor)\n"
    "in a frame from the camera, and write the lens it implies as a lens file:\n"
    "the optical centre at the circle's centre, the ray at fov/2 on its edge\n"
    "(fxd_circle_detect or fxd_circle_detect_fast, fxd_circle_to_lens). The\n"
    "provenance says 'detected' and how (fxd_circle_describe). A frame without\n"
    "a circle is reported with exit code 3.\n"
    "\n"
    "  IMAGE                the frame: PNG (if built with libpng), PGM or PPM\n"
    "  -o, --output LENS    the lens file to write ('-' for stdout) (required)\n"
    "  --proj NAME          the lens's projection (default equidistant; e.g.\n"
    "                       --proj equisolid)\n"
    "  --fov DEG            the field of view the circle spans (default 180; e.g.\n"
    "                       --fov 190)\n"
    "  --method M           robust (default: sub-pixel edge points on rays, a robust\n"
    "                       circle fit; works on a circle cropped by the frame) or\n"
    "                       fast (Li, Fei and Yang: the extreme non-dark pixels)\n"
    "  --threshold N        fast method: a pixel is non-dark when its luma is above\n"
    "                       N (0..254, default 32; e.g. --threshold 20)\n"
    "  -h, --help           this help\n"
    "\n"
    "Examples:\n"
    "  fxd-map detect frame.png -o cam.fxdlens\n"
    "  fxd-map detect frame.png -o cam.fxdlens --proj equisolid --fov 190\n"
    "  fxd-map detect frame.pgm -o cam.fxdlens --method fast --threshold 20\n"
    "\n";

static const char help_preview[] =
    "Usage: fxd-map preview [-o FOOTPRINT] [--scale SCALE] --out WxH [lens flags]\n"
    "                       [view flags] [preview flags]\n"
    "\n"
    "Pictures of what a view (or a --quad or --dual layout) does to the fisheye\n"
    "frame, with the view flags of 'fxd-map gen' (docs/views.md):\n"
    "  the footprint: the frame (--frame IMAGE, the lens's size; else the test\n"
    "    scene rendered through the lens on the view's --mount), dimmed, with\n"
    "    the image of each view's border and grid drawn on it, each cell of a\n"
    "    layout in its own colour (fxd_preview_footprint, _footprint_layout);\n"
    "  the scale map: the output, each pixel coloured by how many source pixels\n"
    "    one output pixel spans, blue where the view magnifies (soft), red where\n"
    "    it decimates (aliasing), white at 1, black without a source\n"
    "    (fxd_preview_scale); the range goes to stderr.\n"
    "At least one of -o and --scale is needed.\n"
    "\n"
    "  -o, --output FOOTPRINT  the footprint image: .png (if built with libpng),\n"
    "                       .ppm, '-' for PPM on stdout\n"
    "  --scale SCALE        the scale map image (e.g. --scale scale.png)\n"
    "  --dim D              footprint: background brightness, 0..1 (default 0.6)\n"
    "  --grid N             footprint: grid lines every 1/N of the view (default 8;\n"
    "                       0 or 1: the border only; e.g. --grid 4)\n"
    "  --border-px N        footprint: border line width, 1..7 px (default 1)\n"
    "  --grid-px N          footprint: grid line width, 1..7 px (default 1)\n"
    "  --grid-alpha A       footprint: grid opacity, above 0 and at most 1 (default\n"
    "                       0.6; e.g. --grid-alpha 0.75)\n"
    "  --measure M          scale map: area (default, sqrt |det J|), max (the most\n"
    "                       decimated direction) or min (the most magnified)\n"
    "  --no-legend          scale map: no colour ramp along the bottom\n"
    "  --no-contours        scale map: no darkened lines at 1/4, 1/2, 1, 2, 4\n"
    "  --ss N               the test scene's supersampling (1..16, default 1)\n"
    "  -h, --help           this help\n"
    "\n"
    "%s"
    "\n"
    TOOL_VIEW_HELP
    "\n"
    "Examples:\n"
    "  fxd-map preview -o where.png --src 960x960 --fov 200 --mount ceiling --quad \\\n"
    "          --out 960x540 --hfov 90 --tilt -30 --border-px 3 --grid-alpha 0.75 --dim 0.7\n"
    "  fxd-map preview -o where.png --scale scale.png --lens cam.fxdlens \\\n"
    "          --frame frame.png --out 1280x720 --pan 30 --fit 0\n"
    "  fxd-map preview --scale scale.ppm --src 1920x1920 --out 1920x1080 --hfov 150 \\\n"
    "          --measure max --no-legend --no-contours\n"
    "  fxd-map preview -o pano.png --src 640x640 --fov 200 --mount ceiling \\\n"
    "          --view panorama --out 960x210 --azimuth -180,180 --elevation -50,10 \\\n"
    "          --vmap tan --grid 4 --grid-px 2 --ss 2\n"
    "  fxd-map preview -o dual.png --src 640x640 --proj equisolid --fov 200 \\\n"
    "          --radius 300 --mount floor --dual --out 960x420 --vmap angle\n"
    "  fxd-map preview -o eq.png --src 960x960 --focal 275 --fov 200 --view equirect \\\n"
    "          --out 640x576 --lon -100,100 --lat -90,90\n"
    "  fxd-map preview -o kb.png --src 1920x1080 --fx 612.4 --fy 611.9 --skew 0.0021 \\\n"
    "          --center 961.2,538.7 --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --fov 200 --out 1280x720 --fit 1 --fit-cap 70 --roll 5\n"
    "  fxd-map preview -o zoom.png --center auto --frame frame.png --fov 190 \\\n"
    "          --out 640x480 --view-focal 800 --tilt 10\n"
    "\n";

static const char help_lens[] =
    "Usage: fxd-map lens write -o LENS [lens flags] [--provenance \"KIND text\"]\n"
    "       fxd-map lens import CALIB.yml|CALIB.json -o LENS [--fisheye|--pinhole]\n"
    "                           [--src WxH] [--fov DEG|fit]\n"
    "       fxd-map lens info LENS\n"
    "\n"
    "Lens description files (docs/lens.md): the one way every tool names a\n"
    "lens (--lens FILE). Run 'fxd-map lens write --help', 'fxd-map lens import\n"
    "--help' or 'fxd-map lens info --help' for the flags of each.\n"
    "\n"
    "Examples:\n"
    "  fxd-map lens write -o cam.fxdlens --src 1920x1080 --focal 612 --fov 200 \\\n"
    "          --provenance \"datasheet Acme F200, nominal figures\"\n"
    "  fxd-map lens import calib.yml -o cam.fxdlens\n"
    "  fxd-map lens info cam.fxdlens\n"
    "\n";

static const char help_lens_write[] =
    "Usage: fxd-map lens write -o LENS [lens flags] [--provenance \"KIND text\"]\n"
    "\n"
    "Write the lens the flags describe as a lens file (atomically), numbers\n"
    "written so that reading the file gives the same lens bit for bit: 'gen\n"
    "--lens LENS' then makes the same map as the flags. The lens is checked as\n"
    "the reader checks it. A summary goes to stderr.\n"
    "\n"
    "  -o, --output LENS    the lens file to write ('-' for stdout) (required)\n"
    "  --provenance \"KIND text\"  how the figures were obtained: KIND is calibrated,\n"
    "                       detected, datasheet, opencv or nominal, the free text\n"
    "                       after it is optional (at most 255 bytes, no control\n"
    "                       byte, no '#' after a blank) (default: nominal; with\n"
    "                       --lens, that file's provenance; with --center auto,\n"
    "                       detected and the circle found) (e.g. --provenance\n"
    "                       \"calibrated 2024-05 bench rig, RMS 0.18 px\")\n"
    "\n"
    "%s"
    "  -h, --help           this help\n"
    "\n"
    "Examples:\n"
    "  fxd-map lens write -o cam.fxdlens --src 1920x1080 --fx 612.4 --fy 611.9 \\\n"
    "          --center 961.2,538.7 --fov 200 --skew 0.0021 \\\n"
    "          --dist kannala-brandt:0.0254,-0.0067,0.0011,-0.00012 \\\n"
    "          --provenance \"calibrated 2024-05 bench rig, 41 views, RMS 0.18 px\"\n"
    "  fxd-map lens write -o nominal.fxdlens --src 1920x1920 --proj equisolid \\\n"
    "          --fov 190 --radius 940\n"
    "  fxd-map lens write -o fit.fxdlens --src 1280x960 --focal 330 \\\n"
    "          --dist opencv:-0.28,0.07,0.0005,-0.0002,-0.008 --proj rectilinear --fov fit\n"
    "  fxd-map lens write -o copy.fxdlens --lens cam.fxdlens --provenance \"datasheet\"\n"
    "  fxd-map lens write -o auto.fxdlens --center auto --frame frame.png --fov 190\n"
    "\n";

static const char help_lens_import[] =
    "Usage: fxd-map lens import CALIB.yml|CALIB.json -o LENS [--fisheye|--pinhole]\n"
    "                           [--src WxH] [--fov DEG|fit]\n"
    "\n"
    "Turn an OpenCV calibration, a cv::FileStorage YAML or JSON file with the\n"
    "camera matrix and the distortion coefficients (docs/lens.md, \"Importing\n"
    "an OpenCV calibration\"), into a lens file: cv::fisheye becomes an\n"
    "equidistant lens with Kannala-Brandt distortion, the pinhole model a\n"
    "rectilinear lens with OpenCV's. The provenance says 'opencv'. A file that\n"
    "cannot be read or used is reported as CALIB:LINE: message, exit code 3.\n"
    "\n"
    "  CALIB                the calibration file ('-' for stdin)\n"
    "  -o, --output LENS    the lens file to write ('-' for stdout) (required)\n"
    "  --fisheye            the file is a cv::fisheye calibration (needed when its D\n"
    "                       has 4 entries and the file does not say which model)\n"
    "  --pinhole            the file is a pinhole (cv::calibrateCamera) calibration\n"
    "  --src WxH            the image size, when the file has none or to override it\n"
    "                       (e.g. --src 1920x1080)\n"
    "  --fov DEG|fit        the lens's field of view (default fit: the smallest\n"
    "                       field whose image covers the frame, inside any fold of\n"
    "                       the distortion; e.g. --fov 190)\n"
    "  -h, --help           this help\n"
    "\n"
    "Examples:\n"
    "  fxd-map lens import calib.yml -o cam.fxdlens\n"
    "  fxd-map lens import fisheye.json -o cam.fxdlens --fisheye --src 1920x1080 --fov 200\n"
    "  fxd-map lens import pinhole.yml -o cam.fxdlens --pinhole --fov fit\n"
    "\n";

static const char help_lens_info[] =
    "Usage: fxd-map lens info LENS\n"
    "\n"
    "Read a lens file and print its fields (projection, image size, centre,\n"
    "focal lengths, skew, field of view, distortion model and coefficients),\n"
    "the widest field of view its projection and distortion allow\n"
    "(fxd_lens_max_fov), where the rays at fov/2 land, and its provenance. A\n"
    "file that is not a valid lens file is reported as LENS:LINE: message,\n"
    "exit code 3.\n"
    "\n"
    "  LENS                 the lens file ('-' for stdin)\n"
    "  -h, --help           this help\n"
    "\n"
    "Example:\n"
    "  fxd-map lens info cam.fxdlens\n"
    "\n";

/* A help text, the lens flags paragraph in place of its "%s", and the exit codes. */
static void print_help(const char *text)
{
    const char *at = strstr(text, "%s");
    if (at != NULL) {
        fwrite(text, 1, (size_t)(at - text), stdout);
        fputs(tool_lens_help, stdout);
        text = at + 2;
    }
    fputs(text, stdout);
    fputs(tool_exit_codes_help, stdout);
}


/* ---- Flags ------------------------------------------------------------------- */

enum {
    F_OUTPUT = 1, F_HELP, F_KIND, F_FRAC, F_CHROMA, F_FORMAT, F_SS, F_GRAY, F_Y4M, F_FRAMES,
    F_MESH_TOL, F_MESH_STEP, F_EMIT_C, F_NOTE, F_MOUNT, F_PROVENANCE, F_FISHEYE, F_PINHOLE,
    F_SRC, F_FOV, F_PROJ, F_METHOD, F_THRESHOLD, F_SCALE, F_DIM, F_GRID, F_BORDER_PX,
    F_GRID_PX, F_GRID_ALPHA, F_MEASURE, F_NO_LEGEND, F_NO_CONTOURS, F_TILE_PLAN
};

/* ---- gen ---------------------------------------------------------------------- */


static const tool_flag gen_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP },
    TOOL_LENS_FLAGS, TOOL_VIEW_FLAGS,
    { "kind", 0, 1, F_KIND }, { "frac", 0, 1, F_FRAC }, { "chroma", 0, 1, F_CHROMA },
    { "format", 0, 1, F_FORMAT }, { "mesh-tolerance", 0, 1, F_MESH_TOL },
    { "mesh-step", 0, 1, F_MESH_STEP }, { "emit-c", 0, 1, F_EMIT_C },
    { "tile-plan", 0, 1, F_TILE_PLAN },
    { NULL, 0, 0, 0 }
};

/* --kind: the first two are fxd_map_kind values, mesh is fxd_mapgen_mesh_lens. */
#define KIND_MESH 2
static const char *const kind_names[] = { "coord", "weights", "mesh", NULL };
static const char *const siting_names[] = { "none", "jpeg", "mpeg2", "paldv", "422", NULL };
static const fxd_chroma_siting siting_values[] = {
    FXD_SITING_NONE, FXD_SITING_CENTER, FXD_SITING_LEFT, FXD_SITING_TOPLEFT, FXD_SITING_422
};
/* --format: auto, dense entry formats, mesh vertex formats. */
enum { FMT_AUTO, FMT_U16, FMT_U24, FMT_S16, FMT_S24 };
static const char *const format_names[] = { "auto", "u16", "u24", "s16", "s24", NULL };

/* Output pixels of the full plane whose entry is valid. The library is the
 * one authority on what "invalid" means, so ask it: remap an all-255 source
 * with fill 0. A valid entry interpolates 255 exactly (its weights sum to
 * 2^2F), an invalid one yields the fill. */
static int count_valid(const fxd_map *map, uint64_t *valid)
{
    const fxd_map_plane *mp = &map->full;
    size_t srcn = (size_t)mp->src_width * mp->src_height;
    size_t dstn = (size_t)mp->width * mp->height, i;
    uint8_t *src = malloc(srcn), *dst = malloc(dstn), fill = 0;
    int st;
    *valid = 0;
    if (src == NULL || dst == NULL) {
        free(src);
        free(dst);
        return FXD_E_NOMEM;
    }
    memset(src, 255, srcn);
    st = fxd_remap_plane_u8(mp, 1, src, mp->src_width, dst, mp->width, &fill, 0, mp->height);
    if (st == FXD_OK) {
        for (i = 0; i < dstn; i++)
            *valid += dst[i] != 0;
    }
    free(src);
    free(dst);
    return st;
}

/* Write `len` bytes to `path` atomically; exit code 5 (or 6) on failure. */
static int write_file(const char *path, const void *buf, size_t len)
{
    int st = fxd_file_write_atomic(path, buf, len), e = errno;
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_output(st), "%s: cannot write: %s (status %d)", path,
                         fxd_status_str(st), st);
    return TOOL_EXIT_OK;
}

/* Write the map, or with `emit_name` its C source, to `path`. */
static int write_output(const char *path, const char *emit_name, const uint8_t *buf,
                        size_t len)
{
    char *ctext = NULL;
    size_t clen = 0;
    int st, rc;
    if (emit_name == NULL)
        return write_file(path, buf, len);
    st = fxd_map_emit_c(emit_name, buf, len, &ctext, &clen);
    if (st == FXD_E_ARG)
        return tool_usage("--emit-c %s: not a C identifier a program may define", emit_name);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot write the map as C: %s (status %d)",
                         fxd_status_str(st), st);
    rc = write_file(path, ctext, clen);
    free(ctext);
    return rc;
}

/* "s=4 (16-px grid, 121x69 s24 vertices), deviation worst 0.0621 px, mean 0.0299 px" */
static void mesh_plane_summary(char *b, size_t n, const fxd_mesh_plane_stats *ps)
{
    snprintf(b, n, "s=%u (%u-px grid, %ux%u %s vertices), deviation worst %.4f px, mean %.4f px",
             ps->step, 1u << ps->step, (unsigned)ps->grid_width, (unsigned)ps->grid_height,
             ps->vertex_format == FXD_EFMT_VERTEX_S16 ? "s16" : "s24", ps->max_dev,
             ps->mean_dev);
}

/* "tile plan 64x32: 30x34 tiles, largest source tile 70x56 (3920 px), reads
 * 1.23 x the source plane per frame" for each plane that has a plan. */
static void print_plans(FILE *f, const char *prefix, const fxd_map *map)
{
    unsigned p;
    for (p = 0; p < 2u; p++) {
        const fxd_map_plane *mp = p ? &map->chroma : &map->full;
        uint64_t area = 0;
        uint32_t t, empty = 0;
        if (mp->tiles == NULL)
            continue;
        for (t = 0; t < mp->tiles_x * mp->tiles_y; t++) {
            fxd_rect o, r;
            if (fxd_map_tile(map, p, t, &o, &r) != FXD_OK)
                break;
            area += (uint64_t)r.w * r.h;
            empty += r.w == 0u;
        }
        fprintf(f, "%s%s tile plan %ux%u: %ux%u tiles (%u without a valid pixel), largest "
                   "source tile %ux%u (%lu px), the tiles read %.3f x the source plane per "
                   "frame\n",
                prefix, p ? "chroma" : "full-plane", (unsigned)mp->tile_w, (unsigned)mp->tile_h,
                (unsigned)mp->tiles_x, (unsigned)mp->tiles_y, (unsigned)empty,
                (unsigned)mp->tile_max_w, (unsigned)mp->tile_max_h,
                (unsigned long)mp->tile_max_w * mp->tile_max_h,
                (double)area / ((double)mp->src_width * mp->src_height));
    }
}

/* gen --chroma 422 --tile-plan and tiles on a 4:2:2 map: refused up front
 * (exit 1), as fxd_map_add_tiles refuses them (FXD_E_UNSUPPORTED). */
static int no_plan_422(void)
{
    return tool_usage("--tile-plan: packed 4:2:2 maps (--chroma 422) have no tile plans yet");
}

/* Replace *buf (a built or loaded map) by the map with a tile plan of
 * tw x th output tiles. */
static int add_plan(uint8_t **buf, size_t *len, uint32_t tw, uint32_t th)
{
    uint8_t *tb = NULL;
    size_t tl = 0;
    int st = fxd_map_add_tiles(*buf, *len, tw, th, &tb, &tl);
    if (st == FXD_E_UNSUPPORTED) {
        free(*buf);
        *buf = NULL;
        return no_plan_422();
    }
    if (st == FXD_E_ARG) {
        fxd_map m;
        int chroma = fxd_map_open(&m, *buf, *len) == FXD_OK && m.chroma.type != 0u;
        free(*buf);
        *buf = NULL;
        return tool_usage("--tile-plan %ux%u: the tile must be 1x1 up to the output size%s",
                          (unsigned)tw, (unsigned)th,
                          chroma ? ", with even sides for a map with chroma" : "");
    }
    free(*buf);
    *buf = NULL;
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory building the tile plan");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "building the tile plan failed: %s (status %d)",
                         fxd_status_str(st), st);
    *buf = tb;
    *len = tl;
    return TOOL_EXIT_OK;
}

/* The provenance text: tool, command, lens, views, kind ("key: value" lines). */
static char *gen_text(int argc, char **argv, const tool_lens_args *la, const fxd_lens *lens,
                      const fxd_lens_provenance *prov, const fxd_view *views, unsigned n,
                      const fxd_layout *layout, const char *layout_kind, const char *kind_line)
{
    char *cmd = tool_join_command(argc, argv), *text;
    char lens_txt[1536], line[512];
    size_t cap, used;
    unsigned k;
    if (cmd == NULL)
        return NULL;
    tool_lens_text(la, lens, prov, lens_txt, sizeof lens_txt);
    cap = strlen(cmd) + strlen(lens_txt) + strlen(kind_line) + (n + 2u) * sizeof line + 64u;
    text = malloc(cap);
    if (text == NULL) {
        free(cmd);
        return NULL;
    }
    used = (size_t)snprintf(text, cap, "tool: fxd-map %s\ncommand: %s\n%s", fxd_version(), cmd,
                            lens_txt);
    free(cmd);
    if (layout_kind != NULL && used < cap)
        used += (size_t)snprintf(text + used, cap - used, "layout: %s, %ux2 cells of %ux%u\n",
                                 layout_kind, layout->count == 4u ? 2u : 1u,
                                 (unsigned)views[0].width, (unsigned)views[0].height);
    for (k = 0; k < n && used < cap; k++) {
        fxd_view_describe(layout_kind != NULL ? &layout->cell[k].view : &views[k], line,
                          sizeof line);
        if (layout_kind != NULL)
            used += (size_t)snprintf(text + used, cap - used, "view: %s; at %u,%u\n", line,
                                     (unsigned)layout->cell[k].x, (unsigned)layout->cell[k].y);
        else
            used += (size_t)snprintf(text + used, cap - used, "view: %s\n", line);
    }
    if (used < cap)
        snprintf(text + used, cap - used, "%s\n", kind_line);
    return text;
}

static int cmd_gen(int argc, char **argv, int first)
{
    tool_args a;
    tool_lens_args la;
    tool_view_args va;
    const char *v, *out_path = NULL, *emit_name = NULL, *layout_kind = NULL;
    uint32_t tile_w = 0, tile_h = 0;
    int have_frac = 0, have_tol = 0, have_step = 0;
    double mesh_tol = 0.1;
    int kind = FXD_KIND_COORD, siting = 0, format = FMT_AUTO;
    unsigned long frac = 8, mesh_step = 0;
    unsigned nviews = 0;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_view views[4];
    static fxd_layout layout;
    fxd_lens_layout ll;
    fxd_mapgen_opts opts;
    fxd_mesh_opts mopts;
    fxd_mesh_stats ms;
    fxd_map map;
    uint8_t *buf = NULL;
    size_t len = 0;
    uint64_t valid = 0;
    char *text = NULL, kind_line[160], mesh_txt[64] = "", what[96], srcdesc[96];
    int id, rc, st;

    tool_set_name("fxd-map", "fxd-map gen");
    tool_lens_args_init(&la);
    tool_view_args_init(&va);
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, gen_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL: return tool_usage("unexpected argument '%s'", v);
        case F_HELP: print_help(help_gen); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_KIND:
            if ((kind = tool_parse_choice("--kind", v, kind_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_FRAC: have_frac = 1; rc = tool_parse_uint("--frac", v, 0, 99, &frac); break;
        case F_CHROMA:
            if ((siting = tool_parse_choice("--chroma", v, siting_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_FORMAT:
            if ((format = tool_parse_choice("--format", v, format_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_MESH_TOL:
            have_tol = 1;
            rc = tool_parse_pixels("--mesh-tolerance", v, &mesh_tol);
            break;
        case F_MESH_STEP:
            have_step = 1;
            rc = tool_parse_uint("--mesh-step", v, FXD_MESH_STEP_MIN, FXD_MESH_STEP_MAX,
                                 &mesh_step);
            break;
        case F_EMIT_C: emit_name = v; break;
        case F_TILE_PLAN: rc = tool_parse_size("--tile-plan", v, &tile_w, &tile_h); break;
        default:
            if ((rc = tool_view_flag(&va, id, v)) < 0)
                rc = tool_lens_flag(&la, id, v);
            if (rc < 0)
                rc = tool_usage("unexpected option");
            break;
        }
        if (rc != 0)
            return rc;
    }

    if (out_path == NULL)
        return tool_usage("-o MAP is required");
    if (!va.have_out)
        return tool_usage("--out WxH is required (the output view size)");
    if (kind == FXD_KIND_WEIGHTS && !have_frac)
        frac = 7;
    if (kind == FXD_KIND_WEIGHTS && (frac < FXD_FRAC_MIN || frac > 7))
        return tool_usage("--frac %lu: the weights kind takes 5..7", frac);
    if (frac < FXD_FRAC_MIN || frac > FXD_FRAC_MAX)
        return tool_usage("--frac %lu: must be %u..%u", frac, (unsigned)FXD_FRAC_MIN,
                          (unsigned)FXD_FRAC_MAX);
    if (kind == FXD_KIND_WEIGHTS && format != FMT_AUTO && format != FMT_U16)
        return tool_usage("--format %s: the weights kind has only u16 entries",
                          format_names[format]);
    if (kind == FXD_KIND_COORD && (format == FMT_S16 || format == FMT_S24))
        return tool_usage("--format %s: a vertex format, for --kind mesh (coord: u16 or u24)",
                          format_names[format]);
    if (kind == KIND_MESH && (format == FMT_U16 || format == FMT_U24))
        return tool_usage("--format %s: the mesh kind takes vertex formats s16 or s24",
                          format_names[format]);
    if ((have_tol || have_step) && kind != KIND_MESH)
        return tool_usage("--mesh-tolerance and --mesh-step go with --kind mesh");
    if (tile_w != 0u && FXD_SITING_IS_422(siting_values[siting]))
        return no_plan_422();
    if (have_tol && have_step)
        return tool_usage("give --mesh-tolerance or --mesh-step, not both");
    if (have_tol && !(mesh_tol > 0.0 && mesh_tol < 1e6))
        return tool_usage("--mesh-tolerance %g: must be above 0 pixels", mesh_tol);
    if ((rc = tool_view_check(&va)) != 0)
        return rc;
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;
    if ((rc = tool_view_build(&va, &lens, views, &nviews, &layout, &layout_kind)) != 0)
        return rc;

    /* Provenance */
    if (kind == KIND_MESH) {
        if (have_step)
            snprintf(mesh_txt, sizeof mesh_txt, ", step %lu", mesh_step);
        else
            snprintf(mesh_txt, sizeof mesh_txt, ", tolerance %.9g px", mesh_tol);
    }
    snprintf(kind_line, sizeof kind_line, "kind: %s, frac %lu, chroma %s, format %s%s",
             kind_names[kind], frac, siting_names[siting], format_names[format], mesh_txt);
    text = gen_text(argc, argv, &la, &lens, &prov, views, nviews, &layout, layout_kind,
                    kind_line);
    if (text == NULL)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");

    ll.lens = &lens;
    ll.layout = &layout;
    if (kind == KIND_MESH) {
        mopts = fxd_mesh_opts_default();
        mopts.frac_bits = (unsigned)frac;
        mopts.siting = siting_values[siting];
        mopts.tolerance = mesh_tol;
        mopts.step = have_step ? (unsigned)mesh_step : 0u;
        mopts.vertex_format = format == FMT_S16   ? (unsigned)FXD_EFMT_VERTEX_S16
                              : format == FMT_S24 ? (unsigned)FXD_EFMT_VERTEX_S24
                                                  : 0u;
        mopts.text = text;
        if (layout_kind != NULL)
            st = fxd_mapgen_mesh(layout.width, layout.height, lens.width, lens.height,
                                 fxd_lens_layout_coord, &ll, &mopts, &buf, &len, &ms);
        else
            st = fxd_mapgen_mesh_lens(&lens, &views[0], &mopts, &buf, &len, &ms);
        if (st == FXD_E_MODEL) {
            free(text);
            return tool_usage("cannot build this map: %s (status %d): --format s16 cannot "
                              "hold vertices of a %ux%u source at --frac %lu (try --format "
                              "auto or s24, or fewer --frac bits)", fxd_status_str(st), st,
                              (unsigned)lens.width, (unsigned)lens.height, frac);
        }
    } else {
        opts = fxd_mapgen_opts_default();
        opts.kind = (fxd_map_kind)kind;
        opts.frac_bits = (unsigned)frac;
        opts.siting = siting_values[siting];
        opts.entry_format = format == FMT_AUTO ? 0u
                            : kind == FXD_KIND_WEIGHTS ? (unsigned)FXD_EFMT_WEIGHTS_U16
                            : format == FMT_U16 ? (unsigned)FXD_EFMT_COORD_U16
                                                : (unsigned)FXD_EFMT_COORD_U24;
        opts.text = text;
        if (layout_kind != NULL)
            st = fxd_mapgen_layout(&lens, &layout, &opts, &buf, &len);
        else
            st = fxd_mapgen_lens(&lens, &views[0], &opts, &buf, &len);
        if (st == FXD_E_MODEL) {
            free(text);
            return tool_usage("cannot build this map: %s (status %d): --format %s with "
                              "--frac %lu cannot address a %ux%u source (try --format auto "
                              "or u24, or fewer --frac bits)", fxd_status_str(st), st,
                              format_names[format], frac, (unsigned)lens.width,
                              (unsigned)lens.height);
        }
    }
    free(text);
    if (st == FXD_E_OVERFLOW)
        return tool_usage("map too large: %s (status %d)", fxd_status_str(st), st);
    if (st == FXD_E_NOMEM)
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory building the map");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "building the map failed: %s (status %d)",
                         fxd_status_str(st), st);
    if (kind == KIND_MESH && !ms.within_tolerance) {
        unsigned p = ms.plane[0].max_dev > mesh_tol ? 0u : 1u;
        free(buf);
        if (layout_kind != NULL)
            return tool_usage("no grid step keeps the %s plane within --mesh-tolerance %g px "
                              "(s=2 deviates %.4f px at worst): a mesh map has one vertex "
                              "grid, which in a %s layout interpolates across the seams "
                              "between the cells, where the source position jumps; use "
                              "--kind coord (or force --mesh-step and accept wrong pixels "
                              "along the seams)", p ? "chroma" : "full", mesh_tol,
                              ms.plane[p].max_dev, layout_kind);
        return tool_usage("no grid step keeps the %s plane within --mesh-tolerance %g px "
                          "(s=2 deviates %.4f px at worst): raise the tolerance, force "
                          "--mesh-step, or use --kind coord",
                          p ? "chroma" : "full", mesh_tol, ms.plane[p].max_dev);
    }
    if (kind == KIND_MESH && layout_kind != NULL && have_step &&
        (ms.plane[0].max_dev > mesh_tol || (ms.planes > 1u && ms.plane[1].max_dev > mesh_tol)))
        tool_msg("warning: the mesh interpolates across the seams of the %s layout: "
                 "positions there are off by up to %.4g px (--kind coord has no seams)",
                 layout_kind, ms.plane[0].max_dev > ms.plane[1].max_dev || ms.planes < 2u
                                  ? ms.plane[0].max_dev : ms.plane[1].max_dev);

    if (tile_w != 0u) {
        rc = add_plan(&buf, &len, tile_w, tile_h);
        if (rc != TOOL_EXIT_OK)
            return rc;
    }

    /* Defence in depth: what we write must pass the reader. */
    st = fxd_map_open(&map, buf, len);
    if (st != FXD_OK) {
        free(buf);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error: the built map does not "
                         "validate: %s (status %d)", fxd_status_str(st), st);
    }
    st = count_valid(&map, &valid);
    if (st != FXD_OK) {
        free(buf);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error counting valid pixels: %s (status %d)",
                         fxd_status_str(st), st);
    }

    rc = write_output(out_path, emit_name, buf, len);
    if (rc != TOOL_EXIT_OK) {
        free(buf);
        return rc;
    }

    if (layout_kind != NULL)
        snprintf(what, sizeof what, "%s layout of %u %s views of %ux%u", layout_kind, nviews,
                 fxd_view_type_name(views[0].type), (unsigned)views[0].width,
                 (unsigned)views[0].height);
    else
        snprintf(what, sizeof what, "%s view", fxd_view_type_name(views[0].type));
    snprintf(srcdesc, sizeof srcdesc, "%ux%u %s %.6g-degree source", (unsigned)lens.width,
             (unsigned)lens.height, fxd_projection_name(lens.proj), lens.fov / RAD);
    {
        double px = (double)map.out_width * map.out_height;
        const char *where = strcmp(out_path, "-") == 0 ? "stdout" : out_path;
        const char *as_c = emit_name != NULL ? " (as C source)" : "";
        if (kind == KIND_MESH) {
            char p0[160], p1[160] = "";
            mesh_plane_summary(p0, sizeof p0, &ms.plane[0]);
            if (ms.planes > 1u)
                mesh_plane_summary(p1, sizeof p1, &ms.plane[1]);
            fprintf(stderr,
                    "fxd-map: wrote %s%s: %ux%u %s of a %s; mesh map, "
                    "F=%u; full plane %s%s%s%s%s; %s; %lu bytes, %.2f%% of the %lu-byte "
                    "dense coord map; %.1f%% of output pixels valid.\n",
                    where, as_c, (unsigned)map.out_width, (unsigned)map.out_height, what,
                    srcdesc, (unsigned)map.full.frac_bits, p0,
                    ms.planes > 1u ? (FXD_SITING_IS_422(map.chroma_siting)
                                      ? "; chroma plane for " : "; chroma plane for C420")
                                   : "",
                    ms.planes > 1u ? tool_siting_name(map.chroma_siting) : "",
                    ms.planes > 1u ? " " : "", p1, mesh_txt + 2, (unsigned long)len,
                    100.0 * (double)len / (double)ms.dense_bytes,
                    (unsigned long)ms.dense_bytes, 100.0 * (double)valid / px);
        } else {
            char nbits[16] = "";
            if (map.full.type == FXD_SECT_WEIGHTS)
                snprintf(nbits, sizeof nbits, ", n=%u", (unsigned)map.full.weight_bits);
            fprintf(stderr,
                    "fxd-map: wrote %s%s: %ux%u %s of a %s; %s map, "
                    "F=%u%s, %s entries%s%s; %lu bytes, %.2f bytes per output pixel; "
                    "%.1f%% of output pixels valid.\n",
                    where, as_c, (unsigned)map.out_width, (unsigned)map.out_height, what,
                    srcdesc, kind_names[kind], (unsigned)map.full.frac_bits, nbits,
                    tool_entry_format_name(map.full.entry_format),
                    map.chroma.type == 0 ? ""
                    : FXD_SITING_IS_422(map.chroma_siting) ? ", chroma plane for "
                                                           : ", chroma plane for C420",
                    map.chroma.type != 0 ? tool_siting_name(map.chroma_siting) : "",
                    (unsigned long)len, (double)len / px, 100.0 * (double)valid / px);
        }
    }
    if (map.full.tiles != NULL)
        print_plans(stderr, "fxd-map: ", &map);
    free(buf);
    return TOOL_EXIT_OK;
}

/* ---- info ---------------------------------------------------------------------- */

/* The argument loop of a subcommand that takes --help and one file:
 * returns -1 with *path set, or the exit code to return now. */
static int one_file_args(int argc, char **argv, int first, const char *help,
                         const char *what, const char *usage, const char **path)
{
    static const tool_flag flags[] = {
        { "help", 'h', 0, F_HELP },
        { NULL, 0, 0, 0 }
    };
    tool_args a;
    const char *v;
    int id;
    *path = NULL;
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, flags, &v)) != TOOL_ARG_END) {
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case F_HELP: print_help(help); return TOOL_EXIT_OK;
        case TOOL_ARG_POSITIONAL:
            if (*path != NULL)
                return tool_usage("one %s at a time ('%s' and '%s')", what, *path, v);
            *path = v;
            break;
        default: return tool_usage("unexpected option");
        }
    }
    if (*path == NULL)
        return tool_usage("%s", usage);
    return -1;
}

static const char *section_type_name(uint32_t t)
{
    switch (t) {
    case FXD_SECT_TEXT: return "text";
    case FXD_SECT_COORD: return "coord";
    case FXD_SECT_WEIGHTS: return "weights";
    case FXD_SECT_MESH: return "mesh";
    case FXD_SECT_SPANS: return "spans";
    case FXD_SECT_TILES: return "tiles";
    default: return "unknown";
    }
}

static const char *siting_long_name(unsigned s)
{
    switch (s) {
    case FXD_SITING_NONE: return "none (no chroma plane)";
    case FXD_SITING_CENTER: return "jpeg (C420jpeg, centred)";
    case FXD_SITING_LEFT: return "mpeg2 (C420mpeg2, left)";
    case FXD_SITING_TOPLEFT: return "paldv (C420paldv, top-left)";
    case FXD_SITING_422: return "422 (4:2:2: YUYV, UYVY, C422; co-sited with even columns, every row)";
    default: return "unknown";
    }
}

static int cmd_info(int argc, char **argv, int first)
{
    const char *path = NULL;
    fxd_map map;
    uint8_t *buf;
    size_t len;
    uint32_t i;
    int rc;

    tool_set_name("fxd-map", "fxd-map info");
    if ((rc = one_file_args(argc, argv, first, help_info, "map file",
                            "which map? (fxd-map info MAP)", &path)) >= 0)
        return rc;
    rc = tool_load_map(path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;

    printf("file: %s (%lu bytes, %lu declared)\n", path, (unsigned long)len,
           (unsigned long)map.size);
    printf("format version: %u.%u\n", (unsigned)map.version_major, (unsigned)map.version_minor);
    printf("output: %ux%u\n", (unsigned)map.out_width, (unsigned)map.out_height);
    printf("source: %ux%u\n", (unsigned)map.src_width, (unsigned)map.src_height);
    printf("chroma siting: %s\n", siting_long_name(map.chroma_siting));
    printf("sections: %u (table at offset %u)\n", (unsigned)map.section_count,
           (unsigned)map.section_table);
    for (i = 0; i < map.section_count; i++) {
        fxd_map_section s;
        if (fxd_map_section_get(&map, i, &s) != FXD_OK)
            continue;
        printf("  [%u] type %s (%u), plane %s (%u), flags 0x%04x%s\n",
               (unsigned)i, section_type_name(s.type), (unsigned)s.type,
               s.plane == FXD_PLANE_FULL ? "full" : s.plane == FXD_PLANE_CHROMA ? "chroma"
               : s.plane == FXD_PLANE_CHROMA422 ? "chroma 4:2:2" : "?",
               (unsigned)s.plane, (unsigned)s.flags,
               (s.flags & FXD_MAP_SECT_CRITICAL) ? " (critical)" : "");
        printf("      offset %u, size %u bytes\n", (unsigned)s.offset, (unsigned)s.size);
        if (s.type == FXD_SECT_COORD || s.type == FXD_SECT_WEIGHTS)
            printf("      %ux%u entries, F=%u, n=%u, entry format %s (%u), %u bytes per entry\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned)s.frac_bits,
                   (unsigned)s.weight_bits, tool_entry_format_name(s.entry_format),
                   (unsigned)s.entry_format, (unsigned)s.entry_size);
        if (s.type == FXD_SECT_MESH)
            printf("      %ux%u vertices, s=%u (a vertex every %u pixels), F=%u, vertex format "
                   "%s (%u), %u bytes per vertex\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned)s.weight_bits,
                   1u << (s.weight_bits & 31u), (unsigned)s.frac_bits,
                   tool_entry_format_name(s.entry_format), (unsigned)s.entry_format,
                   (unsigned)s.entry_size);
        if (s.type == FXD_SECT_SPANS && s.plane <= FXD_PLANE_CHROMA422) {
            const fxd_map_plane *mp = s.plane != FXD_PLANE_FULL ? &map.chroma : &map.full;
            uint64_t npix = 0, nspans = 0;
            uint32_t y, xs[2], cnt, rows_multi = 0, rows_empty = 0;
            for (y = 0; y < mp->height; y++) {
                uint32_t k, *all;
                if (fxd_mesh_row_spans(mp, y, NULL, 0, &cnt) != FXD_OK)
                    break;
                nspans += cnt;
                rows_multi += cnt > 1u;
                rows_empty += cnt == 0u;
                all = cnt > 1u ? malloc((size_t)cnt * 2u * sizeof *all) : xs;
                if (all == NULL || fxd_mesh_row_spans(mp, y, all, cnt, &cnt) != FXD_OK) {
                    if (all != xs)
                        free(all);
                    break;
                }
                for (k = 0; k < cnt; k++)
                    npix += all[2u * k + 1u] - all[2u * k];
                if (all != xs)
                    free(all);
            }
            printf("      %ux%u pixels, %lu spans (%u rows with several, %u without any), "
                   "%u in the span list; %.1f%% of the pixels valid\n",
                   (unsigned)s.width, (unsigned)s.height, (unsigned long)nspans,
                   (unsigned)rows_multi, (unsigned)rows_empty, (unsigned)mp->span_list_len,
                   100.0 * (double)npix / ((double)s.width * s.height));
        }
    }
    print_plans(stdout, "", &map);
    if (map.text != NULL && map.text_len > 0) {
        size_t start = 0, k;
        printf("provenance:\n");
        for (k = 0; k <= map.text_len; k++) {
            if (k == map.text_len || map.text[k] == '\n') {
                if (k > start || k < map.text_len)
                    printf("  %.*s\n", (int)(k - start), map.text + start);
                start = k + 1;
            }
        }
    } else {
        printf("provenance: none\n");
    }
    free(buf);
    if (fflush(stdout) != 0 || ferror(stdout))
        return tool_fail(TOOL_EXIT_OUTPUT, "cannot write to stdout");
    return TOOL_EXIT_OK;
}

/* ---- tiles --------------------------------------------------------------------- */

static const tool_flag tiles_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "tile-plan", 0, 1, F_TILE_PLAN },
    { "help", 'h', 0, F_HELP },
    { NULL, 0, 0, 0 }
};

static int cmd_tiles(int argc, char **argv, int first)
{
    tool_args a;
    const char *v, *path = NULL, *out_path = NULL;
    uint32_t tw = 0, th = 0;
    uint8_t *buf;
    size_t len;
    fxd_map map;
    int id, rc = 0, st;

    tool_set_name("fxd-map", "fxd-map tiles");
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, tiles_flags, &v)) != TOOL_ARG_END) {
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case F_HELP: print_help(help_tiles); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_TILE_PLAN: rc = tool_parse_size("--tile-plan", v, &tw, &th); break;
        case TOOL_ARG_POSITIONAL:
            if (path != NULL)
                return tool_usage("one map at a time ('%s' and '%s')", path, v);
            path = v;
            break;
        default: return tool_usage("unexpected option");
        }
        if (rc != 0)
            return rc;
    }
    if (path == NULL || out_path == NULL || tw == 0u)
        return tool_usage("which map, tile size and output? (fxd-map tiles MAP --tile-plan "
                          "WxH -o OUT)");
    rc = tool_load_map(path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;
    if (FXD_SITING_IS_422(map.chroma_siting)) {
        free(buf);
        return no_plan_422();
    }
    rc = add_plan(&buf, &len, tw, th);
    if (rc != TOOL_EXIT_OK)
        return rc;
    st = fxd_map_open(&map, buf, len);
    if (st != FXD_OK) {
        free(buf);
        return tool_fail(TOOL_EXIT_INTERNAL, "internal error: the map with its plan does not "
                         "validate: %s (status %d)", fxd_status_str(st), st);
    }
    rc = write_file(out_path, buf, len);
    if (rc == TOOL_EXIT_OK) {
        fprintf(stderr, "fxd-map: wrote %s: %lu bytes\n",
                strcmp(out_path, "-") == 0 ? "stdout" : out_path, (unsigned long)len);
        print_plans(stderr, "fxd-map: ", &map);
    }
    free(buf);
    return rc;
}

/* ---- emit-c -------------------------------------------------------------------- */

static const tool_flag emit_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "note", 0, 1, F_NOTE }, { "help", 'h', 0, F_HELP },
    { NULL, 0, 0, 0 }
};

static int write_error(const char *path, int st, int e); /* render's, below */

static int cmd_emit_c(int argc, char **argv, int first)
{
    tool_args a;
    const char *v, *name = NULL, *path = NULL, *out_path = NULL, *note = NULL;
    fxd_map map;
    uint8_t *buf;
    size_t len, clen = 0, all_len;
    char *ctext = NULL, *all;
    int id, rc, st, e;

    tool_set_name("fxd-map", "fxd-map emit-c");
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, emit_flags, &v)) != TOOL_ARG_END) {
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case F_HELP: print_help(help_emit_c); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_NOTE: note = v; break;
        case TOOL_ARG_POSITIONAL:
            if (name == NULL)
                name = v;
            else if (path == NULL)
                path = v;
            else
                return tool_usage("unexpected argument '%s' (fxd-map emit-c NAME MAP -o OUT.c)", v);
            break;
        default: return tool_usage("unexpected option");
        }
    }
    if (name == NULL || path == NULL)
        return tool_usage("which name and map? (fxd-map emit-c NAME MAP -o OUT.c)");
    if (out_path == NULL)
        return tool_usage("-o OUT.c is required");
    if (note != NULL && (strstr(note, "*/") != NULL || strchr(note, '\n') != NULL))
        return tool_usage("--note: one line without \"*/\"");
    rc = tool_load_map(path, &map, &buf, &len);
    if (rc != TOOL_EXIT_OK)
        return rc;
    st = fxd_map_emit_c(name, buf, len, &ctext, &clen);
    free(buf);
    if (st == FXD_E_ARG)
        return tool_usage("'%s' is not a C identifier a program may define", name);
    if (st != FXD_OK)
        return tool_fail(st == FXD_E_NOMEM ? TOOL_EXIT_INTERNAL : TOOL_EXIT_MAP,
                         "%s: cannot write as C: %s (status %d)", path, fxd_status_str(st), st);
    all = ctext;
    all_len = clen;
    if (note != NULL) {
        all_len = strlen(note) + clen + 8u;
        all = malloc(all_len);
        if (all == NULL) {
            free(ctext);
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        }
        all_len = (size_t)snprintf(all, all_len, "/* %s */\n%s", note, ctext);
        free(ctext);
    }
    st = fxd_file_write_atomic(out_path, all, all_len);
    e = errno;
    free(all);
    if (st != FXD_OK)
        return write_error(out_path, st, e);
    return TOOL_EXIT_OK;
}

/* ---- render -------------------------------------------------------------------- */

static const tool_flag render_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP },
    TOOL_LENS_FLAGS, { "mount", 0, 1, F_MOUNT }, { "ss", 0, 1, F_SS }, { "gray", 0, 0, F_GRAY },
    { "y4m", 0, 1, F_Y4M }, { "frames", 0, 1, F_FRAMES }, { "chroma", 0, 1, F_CHROMA },
    { NULL, 0, 0, 0 }
};

static const char *const y4m_chroma_names[] = { "mono", "jpeg", "mpeg2", "paldv", NULL };
static const fxd_y4m_chroma y4m_chroma_values[] = {
    FXD_Y4M_MONO, FXD_Y4M_420JPEG, FXD_Y4M_420MPEG2, FXD_Y4M_420PALDV
};

static int write_error(const char *path, int st, int e)
{
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    return tool_fail(tool_exit_for_output(st), "%s: cannot write: %s (status %d)", path,
                     fxd_status_str(st), st);
}

static int render_y4m(const char *path, const fxd_host_image *rgb, unsigned long frames,
                      fxd_y4m_chroma chroma)
{
    fxd_y4m_header hdr;
    fxd_y4m_writer w;
    fxd_atomic_file af;
    fxd_pixfmt fmt = fxd_y4m_pixfmt(chroma);
    uint32_t W = rgb->width, H = rgb->height;
    size_t rgbn = (size_t)W * H * 3u, fbytes = fxd_image_packed_size(fmt, W, H);
    uint8_t *work = malloc(rgbn), *frame = malloc(fbytes ? fbytes : 1);
    unsigned long k;
    int st, e;

    if (work == NULL || frame == NULL || fbytes == 0) {
        free(work);
        free(frame);
        return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
    }
    memset(&hdr, 0, sizeof hdr);
    hdr.width = W;
    hdr.height = H;
    hdr.fps_num = 25;
    hdr.fps_den = 1;
    hdr.aspect_num = 1;
    hdr.aspect_den = 1;
    hdr.interlace = 'p';
    hdr.chroma = chroma;

    st = fxd_atomic_open(&af, path);
    if (st != FXD_OK) {
        e = errno;
        free(work);
        free(frame);
        return write_error(path, st, e);
    }
    st = fxd_y4m_writer_open(&w, af.fp, &hdr);
    for (k = 0; st == FXD_OK && k < frames; k++) {
        memcpy(work, rgb->data, rgbn);
        pix_stamp_rgb24(work, W, H, (unsigned)k);
        if (fmt == FXD_PIX_GRAY8)
            pix_rgb24_to_y(work, W, H, frame);
        else
            pix_rgb24_to_i420(work, W, H, fxd_y4m_siting(chroma), frame);
        st = fxd_y4m_write_frame(&w, frame);
    }
    e = errno;
    free(work);
    free(frame);
    if (st != FXD_OK) {
        fxd_atomic_abort(&af);
        return write_error(path, st, e);
    }
    st = fxd_atomic_commit(&af);
    if (st != FXD_OK)
        return write_error(path, st, errno);
    return TOOL_EXIT_OK;
}

static int cmd_render(int argc, char **argv, int first)
{
    tool_args a;
    tool_lens_args la;
    const char *v, *out_path = NULL, *y4m_path = NULL;
    unsigned long ss = 3, frames = 25;
    int gray = 0, chroma = 1, mount = 0, id, rc, st;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_host_image rgb, g;
    fxd_image view;

    tool_set_name("fxd-map", "fxd-map render");
    tool_lens_args_init(&la);
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, render_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL: return tool_usage("unexpected argument '%s'", v);
        case F_HELP: print_help(help_render); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_SS: rc = tool_parse_uint("--ss", v, 1, 16, &ss); break;
        case F_GRAY: gray = 1; break;
        case F_Y4M: y4m_path = v; break;
        case F_FRAMES: rc = tool_parse_uint("--frames", v, 0, 1000000, &frames); break;
        case F_CHROMA:
            if ((chroma = tool_parse_choice("--chroma", v, y4m_chroma_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_MOUNT:
            if ((mount = tool_parse_choice("--mount", v, tool_mount_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        default:
            if ((rc = tool_lens_flag(&la, id, v)) < 0)
                rc = tool_usage("unexpected option");
            break;
        }
        if (rc != 0)
            return rc;
    }
    if (out_path == NULL && y4m_path == NULL)
        return tool_usage("nothing to write: give -o IMAGE and/or --y4m FILE");
    if (out_path != NULL && y4m_path != NULL && strcmp(out_path, "-") == 0 &&
        strcmp(y4m_path, "-") == 0)
        return tool_usage("-o and --y4m cannot both write to stdout");
    if (out_path != NULL && tool_has_ext(out_path, ".png") && !fxd_png_available())
        return tool_usage("%s: this build has no PNG support; write .ppm or .pgm", out_path);
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;

    st = fxd_host_image_alloc(&rgb, FXD_PIX_RGB24, lens.width, lens.height);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot allocate a %ux%u image: %s",
                         (unsigned)lens.width, (unsigned)lens.height, fxd_status_str(st));
    st = fxd_scene_render_rgb_mount(&lens, (fxd_mount)fxd_mount_from_name(tool_mount_names[mount]),
                                    (unsigned)ss, rgb.data, rgb.stride);
    if (st != FXD_OK) {
        fxd_host_image_free(&rgb);
        return tool_fail(TOOL_EXIT_INTERNAL, "rendering failed: %s (status %d)",
                         fxd_status_str(st), st);
    }

    rc = TOOL_EXIT_OK;
    if (out_path != NULL) {
        if (gray || tool_has_ext(out_path, ".pgm")) {
            st = fxd_host_image_alloc(&g, FXD_PIX_GRAY8, lens.width, lens.height);
            if (st != FXD_OK) {
                fxd_host_image_free(&rgb);
                return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
            }
            pix_rgb_to_gray8(rgb.data, rgb.stride, 3, g.data, g.stride, lens.width,
                             lens.height);
            view = fxd_host_image_view(&g);
            st = fxd_image_save(out_path, &view);
            fxd_host_image_free(&g);
        } else {
            view = fxd_host_image_view(&rgb);
            st = fxd_image_save(out_path, &view);
        }
        if (st != FXD_OK)
            rc = write_error(out_path, st, errno);
    }
    if (rc == TOOL_EXIT_OK && y4m_path != NULL)
        rc = render_y4m(y4m_path, &rgb, frames, y4m_chroma_values[chroma]);
    fxd_host_image_free(&rgb);
    return rc;
}


/* ---- lens write / import / info ------------------------------------------------ */

static const tool_flag lens_write_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP },
    { "provenance", 0, 1, F_PROVENANCE }, TOOL_LENS_FLAGS,
    { NULL, 0, 0, 0 }
};

/* "KIND text": the source word, then optional free text. */
static int parse_provenance(const char *v, fxd_lens_provenance *prov)
{
    char kind[16];
    size_t n = strcspn(v, " \t"), m;
    const char *t = v + n;
    int s;
    while (*t == ' ' || *t == '\t')
        t++;
    m = strlen(t);
    while (m > 0 && (t[m - 1] == ' ' || t[m - 1] == '\t'))
        m--;
    s = -1;
    if (n < sizeof kind) {
        memcpy(kind, v, n);
        kind[n] = '\0';
        s = fxd_lens_source_from_name(kind);
    }
    if (s < 0)
        return tool_usage("--provenance \"%s\": the first word says how the lens was obtained: "
                          "calibrated, detected, datasheet, opencv or nominal (free text may "
                          "follow)", v);
    if (m >= FXD_LENSFILE_TEXT_MAX)
        return tool_usage("--provenance: the text after '%s' is %lu bytes; a lens file holds "
                          "at most %u", kind, (unsigned long)m,
                          (unsigned)FXD_LENSFILE_TEXT_MAX - 1u);
    memset(prov, 0, sizeof *prov);
    prov->source = (fxd_lens_source)s;
    memcpy(prov->text, t, m);
    prov->text[m] = '\0';
    return 0;
}

/* Write `lens` as a lens file; `bad_lens_exit` is the exit code when the
 * lens cannot be stored (its values beyond the file's ranges). */
static int write_lens_file(const char *path, const fxd_lens *lens,
                           const fxd_lens_provenance *prov, int bad_lens_exit)
{
    char *text = NULL;
    size_t len = 0;
    int st = fxd_lensfile_write(lens, prov, &text, &len), rc;
    if (st == FXD_E_ARG)
        return tool_usage("--provenance: the text may hold no control byte and no '#' "
                          "after a blank (a lens file would read it as a comment)");
    if (st == FXD_E_MODEL)
        return tool_fail(bad_lens_exit, "this lens cannot be stored in a lens file: a value "
                         "is beyond the file's ranges (docs/lens.md, \"Keys\")");
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "cannot write the lens file: %s (status %d)",
                         fxd_status_str(st), st);
    rc = write_file(path, text, len);
    free(text);
    return rc;
}

static void lens_summary(const char *path, const tool_lens_args *la, const fxd_lens *lens,
                         const fxd_lens_provenance *prov)
{
    char desc[1024];
    tool_lens_describe(la, lens, desc, sizeof desc);
    fprintf(stderr, "fxd-map: wrote %s: %s; provenance %s%s%s\n",
            strcmp(path, "-") == 0 ? "stdout" : path, desc, fxd_lens_source_name(prov->source),
            prov->text[0] ? " " : "", prov->text);
}

static int cmd_lens_write(int argc, char **argv, int first)
{
    tool_args a;
    tool_lens_args la;
    const char *v, *out_path = NULL, *prov_arg = NULL;
    fxd_lens lens;
    fxd_lens_provenance prov;
    int id, rc;

    tool_set_name("fxd-map", "fxd-map lens write");
    tool_lens_args_init(&la);
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, lens_write_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL: return tool_usage("unexpected argument '%s'", v);
        case F_HELP: print_help(help_lens_write); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_PROVENANCE: prov_arg = v; break;
        default:
            if ((rc = tool_lens_flag(&la, id, v)) < 0)
                rc = tool_usage("unexpected option");
            break;
        }
        if (rc != 0)
            return rc;
    }
    if (out_path == NULL)
        return tool_usage("-o LENS is required");
    if (!tool_lens_given(&la))
        return tool_usage("which lens? give --src WxH and the lens flags, or --lens FILE");
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;
    if (prov_arg != NULL && (rc = parse_provenance(prov_arg, &prov)) != 0)
        return rc;
    if ((rc = write_lens_file(out_path, &lens, &prov, TOOL_EXIT_USAGE)) != 0)
        return rc;
    lens_summary(out_path, &la, &lens, &prov);
    return TOOL_EXIT_OK;
}

static const tool_flag lens_import_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP },
    { "fisheye", 0, 0, F_FISHEYE }, { "pinhole", 0, 0, F_PINHOLE },
    { "src", 0, 1, F_SRC }, { "fov", 0, 1, F_FOV },
    { NULL, 0, 0, 0 }
};

/* An error of fxd_opencv_parse / fxd_opencv_to_lens: "CALIB:LINE: message". */
static int text_error(const char *name, const fxd_text_error *err)
{
    if (err->status == FXD_E_NOMEM || err->status == FXD_E_ARG)
        return tool_fail(TOOL_EXIT_INTERNAL, "%s: %s (status %d)", name, err->message,
                         err->status);
    if (err->line > 0)
        return tool_fail(TOOL_EXIT_INPUT, "%s:%u: %s", name, err->line, err->message);
    return tool_fail(TOOL_EXIT_INPUT, "%s: %s", name, err->message);
}

static int cmd_lens_import(int argc, char **argv, int first)
{
    tool_args a;
    const char *v, *in_path = NULL, *out_path = NULL, *name;
    fxd_opencv_import_opts o = fxd_opencv_import_opts_default();
    fxd_opencv_calib cal;
    fxd_text_error err;
    fxd_lens lens;
    fxd_lens_provenance prov;
    uint8_t *buf = NULL;
    size_t len = 0;
    double fov_deg = 0.0;
    int id, rc, st, have_fov = 0;

    tool_set_name("fxd-map", "fxd-map lens import");
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, lens_import_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case F_HELP: print_help(help_lens_import); return TOOL_EXIT_OK;
        case TOOL_ARG_POSITIONAL:
            if (in_path != NULL)
                return tool_usage("one calibration file at a time ('%s' and '%s')", in_path, v);
            in_path = v;
            break;
        case F_OUTPUT: out_path = v; break;
        case F_FISHEYE:
        case F_PINHOLE:
            if (o.model >= 0)
                return tool_usage("give --fisheye or --pinhole, once");
            o.model = id == F_FISHEYE ? 1 : 0;
            break;
        case F_SRC: rc = tool_parse_size("--src", v, &o.width, &o.height); break;
        case F_FOV:
            if (have_fov++)
                return tool_usage("--fov given twice");
            if (strcmp(v, "fit") != 0) {
                rc = tool_parse_angle("--fov", v, &fov_deg);
                if (rc == 0 && !(fov_deg > 0.0 && fov_deg <= 360.0))
                    rc = tool_usage("--fov %g: a field of view is above 0 and at most 360 "
                                    "degrees (or fit)", fov_deg);
                o.fov = fov_deg * RAD;
            }
            break;
        default: return tool_usage("unexpected option");
        }
        if (rc != 0)
            return rc;
    }
    if (in_path == NULL)
        return tool_usage("which calibration? (fxd-map lens import CALIB.yml -o LENS)");
    if (out_path == NULL)
        return tool_usage("-o LENS is required");
    name = strcmp(in_path, "-") == 0 ? "stdin" : in_path;

    st = fxd_file_read(in_path, FXD_OPENCV_MAX_LEN, &buf, &len);
    if (st == FXD_E_IO)
        return tool_fail(TOOL_EXIT_INPUT, "%s: cannot read: %s", name, strerror(errno));
    if (st == FXD_E_SIZE)
        return tool_fail(TOOL_EXIT_INPUT, "%s: larger than the %u bytes the importer reads",
                         name, (unsigned)FXD_OPENCV_MAX_LEN);
    if (st != FXD_OK)
        return tool_fail(tool_exit_for_input(st), "%s: cannot read: %s (status %d)", name,
                         fxd_status_str(st), st);
    st = fxd_opencv_parse((const char *)buf, len, &cal, &err);
    free(buf);
    if (st != FXD_OK)
        return text_error(name, &err);
    st = fxd_opencv_to_lens(&cal, &o, &lens, &prov, &err);
    if (st != FXD_OK) {
        rc = text_error(name, &err);
        if (st == FXD_E_PARSE && cal.nd == 4 && cal.fisheye < 0 && o.model < 0)
            tool_msg("give --fisheye or --pinhole to say which model the calibration used");
        return rc;
    }
    if ((rc = write_lens_file(out_path, &lens, &prov, TOOL_EXIT_INPUT)) != 0)
        return rc;
    lens_summary(out_path, NULL, &lens, &prov);
    return TOOL_EXIT_OK;
}

static int cmd_lens_info(int argc, char **argv, int first)
{
    const char *path = NULL;
    fxd_lens lens;
    fxd_lens_provenance prov;
    double fy, half, ex[3], ey[3], sx, sy, rx = -1.0, ry = -1.0;
    unsigned i;
    int rc;

    tool_set_name("fxd-map", "fxd-map lens info");
    if ((rc = one_file_args(argc, argv, first, help_lens_info, "lens file",
                            "which lens file? (fxd-map lens info LENS)", &path)) >= 0)
        return rc;
    if ((rc = tool_lens_read(path, &lens, &prov)) != 0)
        return rc;

    fy = lens.fy > 0.0 ? lens.fy : lens.f;
    half = lens.fov / 2.0;
    ex[0] = sin(half), ex[1] = 0.0, ex[2] = cos(half);
    ey[0] = 0.0, ey[1] = sin(half), ey[2] = cos(half);
    if (fxd_lens_project(&lens, ex, &sx, &sy))
        rx = hypot(sx - lens.cx, sy - lens.cy);
    if (fxd_lens_project(&lens, ey, &sx, &sy))
        ry = hypot(sx - lens.cx, sy - lens.cy);

    printf("file: %s\n", path);
    printf("provenance: %s%s%s\n", fxd_lens_source_name(prov.source), prov.text[0] ? " " : "",
           prov.text);
    printf("projection: %s\n", fxd_projection_name(lens.proj));
    printf("image size: %ux%u\n", (unsigned)lens.width, (unsigned)lens.height);
    printf("center: %.10g, %.10g px\n", lens.cx, lens.cy);
    if (fy == lens.f)
        printf("focal: %.10g px\n", lens.f);
    else
        printf("focal: fx %.10g px, fy %.10g px\n", lens.f, fy);
    printf("skew: %.10g\n", lens.skew);
    printf("fov: %.10g deg\n", lens.fov / RAD);
    if (lens.dist.model == FXD_DIST_NONE) {
        printf("distortion: none\n");
    } else {
        printf("distortion: %s (%s):", fxd_distortion_name(lens.dist.model),
               tool_dist_coeff_names(lens.dist.model));
        for (i = 0; i < lens.dist.n; i++)
            printf(" %.10g", lens.dist.c[i]);
        printf("\n");
    }
    printf("max fov: %.6g deg (the widest field the projection and the distortion map one "
           "to one)\n", fxd_lens_max_fov(&lens) / RAD);
    if (rx >= 0.0 && ry >= 0.0)
        printf("field edge: the rays at fov/2 land %.6g px (along x) and %.6g px (along y) "
               "from the centre\n", rx, ry);
    if (fflush(stdout) != 0 || ferror(stdout))
        return tool_fail(TOOL_EXIT_OUTPUT, "cannot write to stdout");
    return TOOL_EXIT_OK;
}

static int cmd_lens(int argc, char **argv, int first)
{
    const char *sub = first < argc ? argv[first] : NULL;
    tool_set_name("fxd-map", "fxd-map lens");
    if (sub != NULL && strcmp(sub, "write") == 0)
        return cmd_lens_write(argc, argv, first + 1);
    if (sub != NULL && strcmp(sub, "import") == 0)
        return cmd_lens_import(argc, argv, first + 1);
    if (sub != NULL && strcmp(sub, "info") == 0)
        return cmd_lens_info(argc, argv, first + 1);
    if (sub != NULL && (strcmp(sub, "--help") == 0 || strcmp(sub, "-h") == 0)) {
        print_help(help_lens);
        return TOOL_EXIT_OK;
    }
    if (sub == NULL)
        return tool_usage("which lens command? write, import or info");
    return tool_usage("unknown lens command '%s' (write, import or info)", sub);
}

/* ---- detect -------------------------------------------------------------------- */

static const tool_flag detect_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP }, { "proj", 0, 1, F_PROJ },
    { "fov", 0, 1, F_FOV }, { "method", 0, 1, F_METHOD }, { "threshold", 0, 1, F_THRESHOLD },
    { NULL, 0, 0, 0 }
};

static const char *const proj_names[] = {
    "equidistant", "equisolid", "stereographic", "orthographic", "rectilinear", NULL
};
static const char *const method_names[] = { "fast", "robust", NULL };

static int cmd_detect(int argc, char **argv, int first)
{
    tool_args a;
    const char *v, *in_path = NULL, *out_path = NULL;
    fxd_circle_opts co = fxd_circle_opts_default();
    fxd_host_image img;
    fxd_circle c;
    fxd_lens lens;
    fxd_lens_provenance prov;
    double fov_deg = 180.0;
    unsigned long thr = 0;
    int proj = FXD_PROJ_EQUIDISTANT, method = 1, have_thr = 0, id, rc, st;
    char desc[256];

    tool_set_name("fxd-map", "fxd-map detect");
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, detect_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case F_HELP: print_help(help_detect); return TOOL_EXIT_OK;
        case TOOL_ARG_POSITIONAL:
            if (in_path != NULL)
                return tool_usage("one frame at a time ('%s' and '%s')", in_path, v);
            in_path = v;
            break;
        case F_OUTPUT: out_path = v; break;
        case F_PROJ:
            if ((proj = tool_parse_choice("--proj", v, proj_names)) < 0)
                return TOOL_EXIT_USAGE;
            proj = fxd_projection_from_name(proj_names[proj]);
            break;
        case F_FOV: rc = tool_parse_angle("--fov", v, &fov_deg); break;
        case F_METHOD:
            if ((method = tool_parse_choice("--method", v, method_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_THRESHOLD:
            have_thr = 1;
            rc = tool_parse_uint("--threshold", v, 0, 254, &thr);
            break;
        default: return tool_usage("unexpected option");
        }
        if (rc != 0)
            return rc;
    }
    if (in_path == NULL)
        return tool_usage("which frame? (fxd-map detect IMAGE -o LENS)");
    if (out_path == NULL)
        return tool_usage("-o LENS is required");
    if (have_thr && method != 0)
        return tool_usage("--threshold goes with --method fast");
    if (!(fov_deg > 0.0) || fov_deg * RAD / 2.0 > fxd_projection_max_theta((fxd_projection)proj))
        return tool_usage("--fov %g: out of the %s projection's range", fov_deg,
                          fxd_projection_name((fxd_projection)proj));
    co.threshold = (unsigned)(have_thr ? thr : co.threshold);

    if ((rc = tool_load_frame(in_path, &img)) != 0)
        return rc;
    rc = tool_detect_circle(in_path, &img, method == 0, &co, &c);
    fxd_host_image_free(&img);
    if (rc != 0)
        return rc;
    st = fxd_circle_to_lens(&c, (fxd_projection)proj, fov_deg * RAD, &lens);
    if (st == FXD_E_MODEL)
        return tool_usage("the circle found (centre %g,%g, radius %g px) makes no %s lens of "
                          "%g degrees", c.cx, c.cy, c.radius,
                          fxd_projection_name((fxd_projection)proj), fov_deg);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "lens setup failed: %s (status %d)",
                         fxd_status_str(st), st);
    memset(&prov, 0, sizeof prov);
    prov.source = FXD_LENS_DETECTED;
    fxd_circle_describe(&c, desc, sizeof desc);
    snprintf(prov.text, sizeof prov.text, "%s", desc);
    fprintf(stderr, "fxd-map: %s: %s\n", in_path, desc);
    if ((rc = write_lens_file(out_path, &lens, &prov, TOOL_EXIT_INPUT)) != 0)
        return rc;
    lens_summary(out_path, NULL, &lens, &prov);
    return TOOL_EXIT_OK;
}

/* ---- preview ------------------------------------------------------------------- */

static const tool_flag preview_flags[] = {
    { "output", 'o', 1, F_OUTPUT }, { "help", 'h', 0, F_HELP }, { "scale", 0, 1, F_SCALE },
    TOOL_LENS_FLAGS, TOOL_VIEW_FLAGS,
    { "dim", 0, 1, F_DIM }, { "grid", 0, 1, F_GRID }, { "border-px", 0, 1, F_BORDER_PX },
    { "grid-px", 0, 1, F_GRID_PX }, { "grid-alpha", 0, 1, F_GRID_ALPHA },
    { "measure", 0, 1, F_MEASURE }, { "no-legend", 0, 0, F_NO_LEGEND },
    { "no-contours", 0, 0, F_NO_CONTOURS }, { "ss", 0, 1, F_SS },
    { NULL, 0, 0, 0 }
};

static const char *const measure_names[] = { "area", "max", "min", NULL };

static int save_image(const char *path, const fxd_host_image *img)
{
    fxd_image v = fxd_host_image_view(img);
    int st = fxd_image_save(path, &v);
    return st == FXD_OK ? 0 : write_error(path, st, errno);
}

/* The footprint's background: --frame, dimmed, or the scene through the lens. */
static int preview_background(const tool_lens_args *la, const fxd_lens *lens, int mount,
                              unsigned ss, double dim, fxd_host_image *canvas)
{
    fxd_host_image src;
    fxd_image sv, cv;
    fxd_const_image cs;
    int rc, st;
    memset(&src, 0, sizeof src);
    if (la->frame != NULL) {
        if ((rc = tool_load_frame(la->frame, &src)) != 0)
            return rc;
        if (src.width != lens->width || src.height != lens->height) {
            rc = tool_fail(TOOL_EXIT_MISMATCH, "%s is %ux%u but the lens is %ux%u", la->frame,
                           (unsigned)src.width, (unsigned)src.height, (unsigned)lens->width,
                           (unsigned)lens->height);
            fxd_host_image_free(&src);
            return rc;
        }
    } else {
        st = fxd_host_image_alloc(&src, FXD_PIX_RGB24, lens->width, lens->height);
        if (st == FXD_OK)
            st = fxd_scene_render_rgb_mount(lens, (fxd_mount)mount, ss, src.data, src.stride);
        if (st != FXD_OK) {
            if (src.data != NULL)
                fxd_host_image_free(&src);
            return tool_fail(TOOL_EXIT_INTERNAL, "rendering the scene failed: %s (status %d)",
                             fxd_status_str(st), st);
        }
    }
    sv = fxd_host_image_view(&src);
    cs = fxd_image_const(&sv);
    cv = fxd_host_image_view(canvas);
    st = fxd_preview_background(&cs, dim, &cv);
    fxd_host_image_free(&src);
    if (st == FXD_E_FORMAT)
        return tool_fail(TOOL_EXIT_INPUT, "%s: a pixel format the preview cannot draw on",
                         la->frame);
    if (st != FXD_OK)
        return tool_fail(TOOL_EXIT_INTERNAL, "preview background failed: %s (status %d)",
                         fxd_status_str(st), st);
    return 0;
}

static int cmd_preview(int argc, char **argv, int first)
{
    tool_args a;
    tool_lens_args la;
    tool_view_args va;
    const char *v, *out_path = NULL, *scale_path = NULL, *layout_kind = NULL;
    unsigned nviews = 0;
    unsigned long grid, border, gridpx, ss = 1;
    double dim = 0.6;
    int measure = 0, id, rc, st;
    fxd_footprint_opts fo = fxd_footprint_opts_default();
    fxd_scale_opts so = fxd_scale_opts_default();
    fxd_scale_stats stats;
    fxd_lens lens;
    fxd_lens_provenance prov;
    fxd_view views[4];
    static fxd_layout layout;
    fxd_lens_view lv;
    fxd_lens_layout ll;
    fxd_host_image img;
    fxd_image iv;

    tool_set_name("fxd-map", "fxd-map preview");
    tool_lens_args_init(&la);
    la.frame_ok = 1;
    tool_view_args_init(&va);
    tool_args_init(&a, argc, argv, first);
    while ((id = tool_args_next(&a, preview_flags, &v)) != TOOL_ARG_END) {
        rc = 0;
        switch (id) {
        case TOOL_ARG_BAD: return TOOL_EXIT_USAGE;
        case TOOL_ARG_POSITIONAL: return tool_usage("unexpected argument '%s'", v);
        case F_HELP: print_help(help_preview); return TOOL_EXIT_OK;
        case F_OUTPUT: out_path = v; break;
        case F_SCALE: scale_path = v; break;
        case F_DIM:
            rc = tool_parse_number("--dim", v, &dim);
            if (rc == 0 && !(dim >= 0.0 && dim <= 1.0))
                rc = tool_usage("--dim %g: the brightness is 0..1", dim);
            break;
        case F_GRID:
            rc = tool_parse_uint("--grid", v, 0, 1024, &grid);
            fo.grid = (unsigned)grid;
            break;
        case F_BORDER_PX:
            rc = tool_parse_uint("--border-px", v, 1, 7, &border);
            fo.border_px = (unsigned)border;
            break;
        case F_GRID_PX:
            rc = tool_parse_uint("--grid-px", v, 1, 7, &gridpx);
            fo.grid_px = (unsigned)gridpx;
            break;
        case F_GRID_ALPHA:
            rc = tool_parse_number("--grid-alpha", v, &fo.grid_alpha);
            if (rc == 0 && !(fo.grid_alpha > 0.0 && fo.grid_alpha <= 1.0))
                rc = tool_usage("--grid-alpha %g: above 0 and at most 1", fo.grid_alpha);
            break;
        case F_MEASURE:
            if ((measure = tool_parse_choice("--measure", v, measure_names)) < 0)
                return TOOL_EXIT_USAGE;
            break;
        case F_NO_LEGEND: so.legend = 0; break;
        case F_NO_CONTOURS: so.contours = 0; break;
        case F_SS: rc = tool_parse_uint("--ss", v, 1, 16, &ss); break;
        default:
            if ((rc = tool_view_flag(&va, id, v)) < 0)
                rc = tool_lens_flag(&la, id, v);
            if (rc < 0)
                rc = tool_usage("unexpected option");
            break;
        }
        if (rc != 0)
            return rc;
    }
    if (out_path == NULL && scale_path == NULL)
        return tool_usage("nothing to write: give -o FOOTPRINT and/or --scale SCALE");
    if (out_path != NULL && scale_path != NULL && strcmp(out_path, "-") == 0 &&
        strcmp(scale_path, "-") == 0)
        return tool_usage("-o and --scale cannot both write to stdout");
    if ((out_path != NULL && tool_has_ext(out_path, ".png") && !fxd_png_available()) ||
        (scale_path != NULL && tool_has_ext(scale_path, ".png") && !fxd_png_available()))
        return tool_usage("this build has no PNG support; write .ppm");
    if (!va.have_out)
        return tool_usage("--out WxH is required (the output view size)");
    so.measure = measure == 1 ? FXD_SCALE_MAX : measure == 2 ? FXD_SCALE_MIN : FXD_SCALE_AREA;
    if ((rc = tool_view_check(&va)) != 0)
        return rc;
    if ((rc = tool_lens_build(&la, &lens, &prov)) != 0)
        return rc;
    if ((rc = tool_view_build(&va, &lens, views, &nviews, &layout, &layout_kind)) != 0)
        return rc;

    if (out_path != NULL) {
        uint8_t rgb[3];
        st = fxd_host_image_alloc(&img, FXD_PIX_RGB24, lens.width, lens.height);
        if (st != FXD_OK)
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        rc = preview_background(&la, &lens, va.mount, (unsigned)ss, dim, &img);
        if (rc == 0) {
            iv = fxd_host_image_view(&img);
            fxd_preview_palette(0, rgb);
            st = layout_kind != NULL ? fxd_preview_footprint_layout(&lens, &layout, &fo, &iv)
                                     : fxd_preview_footprint(&lens, &views[0], rgb, &fo, &iv);
            rc = st == FXD_OK ? save_image(out_path, &img)
                              : tool_fail(TOOL_EXIT_INTERNAL, "drawing the footprint failed: "
                                          "%s (status %d)", fxd_status_str(st), st);
        }
        fxd_host_image_free(&img);
        if (rc != 0)
            return rc;
        fprintf(stderr, "fxd-map: wrote %s: the footprint of the %ux%u %s%s on the %ux%u %s\n",
                strcmp(out_path, "-") == 0 ? "stdout" : out_path, (unsigned)va.ow, (unsigned)va.oh,
                layout_kind != NULL ? layout_kind : fxd_view_type_name(views[0].type),
                layout_kind != NULL ? " layout" : " view", (unsigned)lens.width,
                (unsigned)lens.height, la.frame != NULL ? la.frame : "test scene");
    }
    if (scale_path != NULL) {
        fxd_coord_fn fn = layout_kind != NULL ? fxd_lens_layout_coord : fxd_lens_view_coord;
        void *ctx = layout_kind != NULL ? (void *)&ll : (void *)&lv;
        lv.lens = &lens;
        lv.view = &views[0];
        ll.lens = &lens;
        ll.layout = &layout;
        st = fxd_host_image_alloc(&img, FXD_PIX_RGB24, va.ow, va.oh);
        if (st != FXD_OK)
            return tool_fail(TOOL_EXIT_INTERNAL, "out of memory");
        iv = fxd_host_image_view(&img);
        st = fxd_preview_scale(va.ow, va.oh, fn, ctx, &so, &iv, &stats);
        rc = st == FXD_OK ? save_image(scale_path, &img)
                          : tool_fail(TOOL_EXIT_INTERNAL, "the scale map failed: %s (status %d)",
                                      fxd_status_str(st), st);
        fxd_host_image_free(&img);
        if (rc != 0)
            return rc;
        if (stats.valid > 0)
            fprintf(stderr, "fxd-map: wrote %s: %s scale %.3g..%.3g source px per output px; "
                    "%.1f%% of the valid pixels magnified (below 1), %.1f%% decimated (above "
                    "1)\n", strcmp(scale_path, "-") == 0 ? "stdout" : scale_path,
                    measure_names[measure], stats.min, stats.max,
                    100.0 * (double)stats.magnified / (double)stats.valid,
                    100.0 * (double)stats.decimated / (double)stats.valid);
        else
            fprintf(stderr, "fxd-map: wrote %s: no output pixel has a source\n",
                    strcmp(scale_path, "-") == 0 ? "stdout" : scale_path);
    }
    return TOOL_EXIT_OK;
}

/* ---- main ---------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    tool_set_name("fxd-map", "fxd-map");
    if (argc >= 2) {
        const char *sub = argv[1];
        if (strcmp(sub, "gen") == 0)
            return cmd_gen(argc, argv, 2);
        if (strcmp(sub, "info") == 0)
            return cmd_info(argc, argv, 2);
        if (strcmp(sub, "render") == 0)
            return cmd_render(argc, argv, 2);
        if (strcmp(sub, "tiles") == 0)
            return cmd_tiles(argc, argv, 2);
        if (strcmp(sub, "emit-c") == 0)
            return cmd_emit_c(argc, argv, 2);
        if (strcmp(sub, "lens") == 0)
            return cmd_lens(argc, argv, 2);
        if (strcmp(sub, "detect") == 0)
            return cmd_detect(argc, argv, 2);
        if (strcmp(sub, "preview") == 0)
            return cmd_preview(argc, argv, 2);
        if (strcmp(sub, "--help") == 0 || strcmp(sub, "-h") == 0) {
            fputs(help_main, stdout);
            print_help(help_gen);
            return TOOL_EXIT_OK;
        }
        if (strcmp(sub, "--version") == 0) {
            printf("fxd-map %s\n", fxd_version());
            return TOOL_EXIT_OK;
        }
        if (sub[0] != '-')
            return tool_usage("unknown subcommand '%s' (gen, info, emit-c, render, lens, "
                              "detect or preview)", sub);
    } else {
        fputs(help_main, stderr);
        return TOOL_EXIT_USAGE;
    }
    return cmd_gen(argc, argv, 1);
}
