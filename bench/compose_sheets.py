#!/usr/bin/python3
"""Contact sheet of two LOD chains of one model, one above the other, with one camera per row.

Usage: /usr/bin/python3 bench/compose_sheets.py OURS.glb OUT.png --input IN.gltf --peer A.glb,B.glb,...
           [--ratios 0.5,0.25,...] [--size 232] [--views front,3q,3q+wire] [--ss 2] [--fov 30]
           [--title TEXT] [--ours-label TEXT] [--peer-label TEXT] [--zoom F --pan=DX,DY] [--cull]

OURS.glb is a gltf-lod output (MSFT_lod chains): its strip shows L0..L(N-1), N = 1 + the number of
peer files, every chain at level k in column k (a chain that ended early shows its last level and
the label says how many chains are short). The peer strip below shows IN (the input) and then each
--peer file (e.g. gltfpack's outputs at -si 0.5, 0.25, ...) as one column each. Both strips use
the same camera in each row: it is fitted to all columns of both strips, so every cell of a row is
at the same scale and position and any two cells can be compared directly.

Each column is labelled with the triangles drawn, and with the count asked for (the input's count
times 0.5^k, or times --ratios[k-1] for the peer); a level that stays more than 10 % above the
count asked is marked in red, "no reduction" when it draws as many triangles as the column before.

Uses bench/render_lods.py as a library (same loader, shading and labels). When a peer file has an
image it could not embed (gltfpack's WASM build writes "data:image/png;base64,ERR/" when it cannot
read a PNG), the input's image with the same index is drawn instead and the sheet says so (when
the input's image cannot be read either, both strips fall back to the factor).
"""
import argparse, os, sys, time
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render_lods as rl  # noqa: E402


def count(n):
    n = int(round(n))
    return '%.2fM' % (n / 1e6) if n >= 10 ** 6 else format(n, ',')


def broken_images(doc):
    return [i for i, im in enumerate(doc.js.get('images', []))
            if im.get('uri', '').startswith('data:') and im['uri'].rstrip('/').endswith('ERR')]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('ours')
    ap.add_argument('output')
    ap.add_argument('--input', required=True, help='the model both chains were made from (the peer strip\'s L0)')
    ap.add_argument('--peer', required=True, help='comma-separated peer outputs, one column each after L0')
    ap.add_argument('--ratios', help='comma-separated ratios the peer files were asked for (default 0.5^k)')
    ap.add_argument('--size', type=int, default=232)
    ap.add_argument('--views', default='front,3q,3q+wire')
    ap.add_argument('--ss', type=int, default=2)
    ap.add_argument('--fov', type=float, default=30.0)
    ap.add_argument('--cull', action='store_true')
    ap.add_argument('--zoom', type=float, default=1.0, help='magnify the fitted view (default 1)')
    ap.add_argument('--pan', default='0,0', help='with --zoom: move the view by DX,DY fractions of the cell')
    ap.add_argument('--title')
    ap.add_argument('--ours-label', default='gltf-lod')
    ap.add_argument('--peer-label', default='peer')
    a = ap.parse_args(argv)
    a.wire, a.yaw, a.pitch = False, None, None
    views = rl.parse_views(a)
    pan = tuple(float(v) for v in a.pan.split(','))
    peers = [p for p in a.peer.split(',') if p]
    ncol = 1 + len(peers)
    ratios = [float(r) for r in a.ratios.split(',')] if a.ratios else [0.5 ** (k + 1) for k in range(len(peers))]
    if len(ratios) != len(peers):
        raise SystemExit('compose_sheets: %d ratios for %d peer files' % (len(ratios), len(peers)))

    t0 = time.time()
    try:
        ours = rl.Scene(rl.Doc(a.ours), a.cull)
        ours_cols = [ours.column(k) for k in range(ncol)]
        in_doc = rl.Doc(a.input)
        peer_cols = [(rl.Scene(in_doc, a.cull).column(0)[0], 0)]
        substituted = 0
        in_imgs = {}

        def input_image(src):
            if src not in in_imgs:
                in_imgs[src] = in_doc._decode(src)
            return in_imgs[src]
        for p in peers:
            d = rl.Doc(p)
            bad = broken_images(d)
            if bad and len(d.js.get('images', [])) == len(in_doc.js.get('images', [])):
                for i in bad:
                    d._img[i] = input_image(i)
                    substituted += d._img[i] is not None
            elif bad:
                rl.note('%s: %d images not embedded and the image lists differ; using the factor' % (p, len(bad)))
            sc = rl.Scene(d, a.cull)
            if sc.chains:
                rl.note('%s has MSFT_lod chains; showing its L0' % p)
            peer_cols.append((sc.column(0)[0], 0))
    except (rl.RenderError, OSError, ValueError, KeyError, IndexError) as e:
        print('compose_sheets: %s' % e, file=sys.stderr)
        return 1
    t_load = time.time() - t0

    soups = [s for s, _ in ours_cols] + [s for s, _ in peer_cols]
    allP = np.concatenate([s.P.reshape(-1, 3) for s in soups if s.count] or [np.zeros((1, 3))])
    lo, hi = allP.min(0), allP.max(0)
    center, radius = (lo + hi) / 2, max(np.linalg.norm(hi - lo) / 2, 1e-9)

    S, ss = a.size, max(1, a.ss)
    ls = 2 if S >= 200 else 1
    lh = 10 * ls
    head = lh + 6            # title
    sec = lh + 8             # strip header
    lab = 2 * lh + 6         # column labels
    strip = sec + lab + S * len(views)
    gap = 6
    W = S * ncol
    sheet = np.full((head + 2 * strip + gap, W, 3), 255, np.uint8)
    rl.draw_text(sheet, 6, 4, a.title or os.path.basename(a.input), ls, maxw=W - 12)

    base = ours_cols[0][0].count
    nch = len(ours.chains)

    def labels(cols, asked, peer):
        lines = []
        for k, (sp, short) in enumerate(cols):
            if k == 0:
                lines.append(('L0  %s tris' % count(sp.count), 'original', False))
                continue
            first = 'L%d  %s tris' % (k, count(sp.count))
            want = asked[k]
            if sp.count >= cols[k - 1][0].count:
                extra, red = 'no reduction, asked %s' % count(want), True
            elif sp.count > 1.1 * want:
                extra, red = 'asked %s, stopped above' % count(want), True
            else:
                extra, red = 'asked %s' % count(want), False
            if not peer and short:
                end = ('chain ended at L%d' % (len(ours.chains[0]) - 1) if nch == 1 else
                       '%d/%d chains ended' % (short, nch))
                extra, red = '%s, asked %s' % (end, count(want)), True
            lines.append((first, extra, red))
        return lines

    ours_lines = labels(ours_cols, [base * 0.5 ** k for k in range(ncol)], False)
    pbase = peer_cols[0][0].count
    peer_lines = labels(peer_cols, [pbase] + [pbase * r for r in ratios], True)
    ptags = [''] + ['-si %g' % r for r in ratios]
    texts = [l[0] for l in ours_lines] + [l[1] for l in ours_lines + peer_lines]
    texts += [l[0] + ('  (%s)' % t if t else '') for l, t in zip(peer_lines, ptags)]
    fit = ls
    while fit > 1 and max(rl.text_width(t, fit) for t in texts) > S - 8:
        fit -= 1

    def header(y0, text, sub, cols_lines, tags):
        sheet[y0:y0 + sec - 2] = (232, 236, 242)
        rl.draw_text(sheet, 6, y0 + 4, text, ls, (20, 40, 90), maxw=W - 12)
        if sub:
            w = rl.text_width(sub, 1)
            rl.draw_text(sheet, W - w - 6, y0 + sec - 12, sub, 1, (150, 60, 30))
        for k, (first, extra, red) in enumerate(cols_lines):
            x = k * S + 6
            tag = tags[k]
            rl.draw_text(sheet, x, y0 + sec + 2, first + ('  (%s)' % tag if tag else ''), fit, maxw=S - 8)
            rl.draw_text(sheet, x, y0 + sec + 2 + lh, extra, fit, (190, 40, 30) if red else (90, 90, 90), maxw=S - 8)

    y_ours = head
    y_peer = head + strip + gap
    sheet[y_peer - gap // 2 - 1:y_peer - gap // 2 + 1] = (120, 120, 120)
    header(y_ours, a.ours_label, '', ours_lines, [''] * ncol)
    sub = ('gltfpack did not embed the PNGs; drawn with the input\'s images' if substituted else '')
    absent = [i for i, v in in_doc._img.items() if v is None]
    if absent:
        sub = 'input image %s missing: both strips untextured' % ','.join(map(str, sorted(absent)))
    header(y_peer, a.peer_label, sub, peer_lines, ptags)

    t1 = time.time()
    for r, (vname, (yaw, pitch), wire) in enumerate(views):
        cam = rl.Camera(yaw, pitch, center, radius, a.fov)
        cam.fit(soups, S * ss, S * ss, zoom=a.zoom, pan=pan)
        for strip_i, (y_strip, cols) in enumerate(((y_ours, ours_cols), (y_peer, peer_cols))):
            y0 = y_strip + sec + lab + r * S
            for k, (sp, _) in enumerate(cols):
                tc = time.time()
                img = rl.ViewRender(sp, cam, S * ss, S * ss, ss, wire, a.cull).image()
                img = img.reshape(S, ss, S, ss, 3).mean((1, 3))
                sheet[y0:y0 + S, k * S:(k + 1) * S] = np.round(rl.linear_to_srgb(img) * 255).astype(np.uint8)
                print('  view %s %s L%d rendered in %.2f s' % (vname, ('ours', 'peer')[strip_i], k, time.time() - tc))
            if len(views) > 1:
                rl.draw_text(sheet, 4, y0 + 3, vname, 1, (90, 90, 90))
    for y_strip in (y_ours, y_peer):
        y0 = y_strip + sec + lab
        sheet[y0:y0 + S * len(views), ::S][:, 1:] = 200  # thin column separators
    rl.png_encode(a.output, sheet)
    for name, ls_ in (('ours', ours_lines), ('peer', peer_lines)):
        print('%s: %s' % (name, '; '.join('%s%s' % (f, ' (' + e + ')' if e else '') for f, e, _ in ls_)))
    print('wrote %s (%dx%d, %d KB): load %.2f s, render %.2f s' % (a.output, W, sheet.shape[0],
          os.path.getsize(a.output) // 1024, t_load, time.time() - t1))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
