# Writes the scale-benchmark inputs of bench/RESULTS.md ("Scale"): python3 bench/scale_inputs.py big
# -> grid5m.glb (a 1581 x 1581 quad grid, 4,999,122 triangles, 2,502,724 vertices, wavy in z);
# python3 bench/scale_inputs.py big20 -> grid20m.glb (3162 x 3162 quads, 19,996,488 triangles,
# 10,004,569 vertices: the linear-growth check); python3 bench/scale_inputs.py scene ->
# scene2000.glb (2,000 meshes of 288 triangles, one node each).
import array, math, struct, json, sys
def grid(n, x0=0.0):
    p = array.array('f')
    for y in range(n+1):
        for x in range(n+1):
            p.extend((x0 + x*0.01, y*0.01, 0.05*math.sin(x*0.05)*math.cos(y*0.07)))
    idx = array.array('I')
    for y in range(n):
        r = y*(n+1)
        for x in range(n):
            a = r+x; b=a+1; c=a+n+1; d=c+1
            idx.extend((a,b,d,a,d,c))
    return p, idx
def write(path, meshes):
    bin_ = bytearray(); views=[]; accs=[]; ms=[]; nodes=[]
    for i,(p,idx) in enumerate(meshes):
        pb=p.tobytes(); ib=idx.tobytes()
        xs=p[0::3]; ys=p[1::3]; zs=p[2::3]
        views.append({"buffer":0,"byteOffset":len(bin_),"byteLength":len(pb),"target":34962}); bin_+=pb
        views.append({"buffer":0,"byteOffset":len(bin_),"byteLength":len(ib),"target":34963}); bin_+=ib
        accs.append({"bufferView":2*i,"componentType":5126,"type":"VEC3","count":len(p)//3,"min":[min(xs),min(ys),min(zs)],"max":[max(xs),max(ys),max(zs)]})
        accs.append({"bufferView":2*i+1,"componentType":5125,"type":"SCALAR","count":len(idx)})
        ms.append({"primitives":[{"attributes":{"POSITION":2*i},"indices":2*i+1}]}); nodes.append({"mesh":i})
    j={"asset":{"version":"2.0"},"buffers":[{"byteLength":len(bin_)}],"bufferViews":views,"accessors":accs,"meshes":ms,"nodes":nodes,"scenes":[{"nodes":list(range(len(nodes)))}],"scene":0}
    t=json.dumps(j).encode(); t+=b' '*((4-len(t)%4)%4)
    with open(path,'wb') as f:
        f.write(b'glTF'+struct.pack('<II',2,12+8+len(t)+8+len(bin_))+struct.pack('<I',len(t))+b'JSON'+t+struct.pack('<I',len(bin_))+b'BIN\0'+bin_)
if sys.argv[1]=='big': write('grid5m.glb',[grid(1581)])
elif sys.argv[1]=='big20': write('grid20m.glb',[grid(3162)])
else: write('scene2000.glb',[grid(12, x0=i*0.2) for i in range(2000)])
