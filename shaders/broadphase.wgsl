// Cell binning and a deterministic counting sort into cell order: count (atomic), scan, scatter
// (atomic), then each cell's particles sorted by id, so that the order in which any particle
// meets its partners never depends on the GPU's scheduling.

const SCAN_THREADS: u32 = 256u;

fn cell_coords(p: vec3<i32>) -> vec3<u32> {
    let q = (p - P.grid_origin.xyz) / P.cell_size;
    return vec3<u32>(clamp(q, vec3<i32>(0), vec3<i32>(P.grid_dims.xyz) - vec3<i32>(1)));
}

fn cell_index(c: vec3<u32>) -> u32 {
    return (c.z * P.grid_dims.y + c.y) * P.grid_dims.x + c.x;
}

@compute @workgroup_size(64)
fn bin_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let cell = cell_index(cell_coords(pos[i].xyz));
    cell_of[i] = cell;
    atomicAdd(&cell_count[cell], 1u);
}

var<workgroup> partial: array<u32, SCAN_THREADS>;

// Exclusive prefix sum of the counts into cell_start and cell_end (the scatter's cursors), one
// workgroup, each thread a contiguous run of cells; clears the counts for the next step.
@compute @workgroup_size(256)
fn scan_cells(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let cells = P.grid_dims.w;
    let run = (cells + SCAN_THREADS - 1u) / SCAN_THREADS;
    let first = min(t * run, cells);
    let last = min(first + run, cells);
    var sum = 0u;
    for (var k = first; k < last; k++) {
        sum += atomicLoad(&cell_count[k]);
    }
    partial[t] = sum;
    workgroupBarrier();
    // Hillis–Steele inclusive scan of the per-thread sums.
    for (var stride = 1u; stride < SCAN_THREADS; stride *= 2u) {
        var add = 0u;
        if (t >= stride) {
            add = partial[t - stride];
        }
        workgroupBarrier();
        partial[t] += add;
        workgroupBarrier();
    }
    var running = partial[t] - sum;
    for (var k = first; k < last; k++) {
        let c = atomicLoad(&cell_count[k]);
        cell_start[k] = running;
        atomicStore(&cell_end[k], running);
        atomicStore(&cell_count[k], 0u);
        running += c;
    }
}

@compute @workgroup_size(64)
fn scatter_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let slot = atomicAdd(&cell_end[cell_of[i]], 1u);
    sorted[slot] = i;
}

// Insertion sort of each cell's few particles by id.
@compute @workgroup_size(64)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= P.grid_dims.w) {
        return;
    }
    let first = cell_start[k];
    let last = atomicLoad(&cell_end[k]);
    for (var s = first + 1u; s < last; s++) {
        let moving = sorted[s];
        let id = pos[moving].w;
        var t = s;
        while (t > first && pos[sorted[t - 1u]].w > id) {
            sorted[t] = sorted[t - 1u];
            t -= 1u;
        }
        sorted[t] = moving;
    }
}
