function M = snaprom_model_prepare(S, caller)
% SNAPROM_MODEL_PREPARE  Checks a model struct from `snaprom export --format mat` (S = load('M.mat'))
%   and precomputes what interpolation between grid points needs (per-point entries as columns, the
%   grid axes, and for monotone_cubic the PCHIP slopes of every entry, as LpvInterpolator does).
  if ~isstruct(S) || ~isscalar(S)
    error('snaprom:input', '%s: the model must be the struct S = load(''M.mat'') of a snaprom MAT export', caller);
  end
  method = field_or(S, 'method', '');
  kind = field_or(S, 'kind', '');
  if strcmp(kind, 'bank') || (isempty(kind) && any(strcmp(method, {'dmdc', 'admdc'})))
    error('snaprom:bank', ['%s: this ''%s'' model is a bank of independent local models (kind = bank: ' ...
          'DMDc/aDMDc, each member with its own basis, no common reduced state), not an LPV model; its ' ...
          'matrices must not be interpolated between grid points. Simulate it with `snaprom simulate`'], ...
          caller, method);
  end
  if ~isempty(kind) && ~strcmp(kind, 'lpv')
    error('snaprom:input', '%s: kind = ''%s'', expected ''lpv''', caller, kind);
  end
  need = {'grid_rho', 'F', 'G', 'L', 'H', 'D', 'P', 'zbar', 'ubar', 'ybar', 'dt'};
  for i = 1:numel(need)
    if ~isfield(S, need{i})
      error('snaprom:input', '%s: the model struct has no field ''%s'' (not a snaprom MAT export?)', caller, need{i});
    end
  end
  M.grid = double(S.grid_rho);
  [ng, nr] = size(M.grid);
  M.ng = ng;
  M.nr = nr;
  M.nz = size(S.F, 1);
  M.nu = size(S.G, 2);
  M.ny = size(S.H, 1);
  M.dt = double(S.dt);
  M.algebraic = logical(field_or(S, 'algebraic', true));
  M.interpolation = field_or(S, 'interpolation', 'linear');
  M.out_of_grid = field_or(S, 'out_of_grid', 'error');
  names = field_or(S, 'parameter_names', {});
  if numel(names) ~= nr
    names = arrayfun(@(c) sprintf('rho%d', c), 1:nr, 'UniformOutput', false);
  end
  M.parameter_names = names;
  shapes = struct('F', [M.nz M.nz], 'G', [M.nz M.nu], 'L', [M.nz M.nu], 'H', [M.ny M.nz], ...
                  'D', [M.ny M.nu], 'P', [M.ny M.nu], 'zbar', [M.nz 1], 'ubar', [M.nu 1], 'ybar', [M.ny 1]);
  if isfield(S, 'xbar') && ~isempty(S.xbar)
    shapes.xbar = [size(S.xbar, 1) 1];
  end
  if isfield(S, 'W') && ~isempty(S.W)
    shapes.W = [size(S.W, 1) M.nz];
  end
  M.members = fieldnames(shapes)';
  for i = 1:numel(M.members)
    k = M.members{i};
    v = double(S.(k));
    sz = shapes.(k);
    if numel(v) ~= prod(sz) * ng
      error('snaprom:input', '%s: field %s has %s entries, expected [%d %d] per grid point x %d points', ...
            caller, k, mat2str(size(v)), sz(1), sz(2), ng);
    end
    M.value.(k) = reshape(v, prod(sz), ng);
    M.shape.(k) = sz;
  end
  if isfield(S, 'V')
    M.V = double(S.V);
  else
    M.V = [];
  end
  M.axes = cell(1, nr);
  for c = 1:nr
    M.axes{c} = unique(M.grid(:, c))';
  end
  if nr > 1
    % Rectilinear: the full tensor product of the axes in lexicographic order (core/grid.h).
    sizes = cellfun(@numel, M.axes);
    ok = prod(sizes) == ng;
    for k = 0:ng - 1
      if ~ok, break; end
      r = k;
      for c = nr:-1:1
        idx = mod(r, sizes(c));
        r = floor(r / sizes(c));
        ok = ok && M.grid(k + 1, c) == M.axes{c}(idx + 1);
      end
    end
    if ~ok
      error('snaprom:input', '%s: the %d-point grid is not rectilinear (tensor product); scattered grids are not supported', caller, ng);
    end
  end
  M.cubic = strcmp(M.interpolation, 'monotone_cubic');
  if ~M.cubic && ~strcmp(M.interpolation, 'linear')
    error('snaprom:input', '%s: interpolation = ''%s'', expected linear or monotone_cubic', caller, M.interpolation);
  end
  M.slope = struct();
  if M.cubic
    if nr ~= 1
      error('snaprom:input', '%s: monotone_cubic interpolation needs a 1-D grid (n_rho = 1); this grid has n_rho = %d (use linear)', caller, nr);
    end
    if ng >= 2
      for i = 1:numel(M.members)
        k = M.members{i};
        M.slope.(k) = snaprom_pchip_slopes(M.grid(:, 1), M.value.(k)')';
      end
    end
  end
end

function v = field_or(S, name, default)
  if isfield(S, name)
    v = S.(name);
  else
    v = default;
  end
end
