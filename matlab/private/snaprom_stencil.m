function [idx, vw, sw, outside] = snaprom_stencil(M, rho, policy)
% SNAPROM_STENCIL  Interpolation weights at rho (1 x n_rho), as LpvInterpolator::stencil and
%   Grid::weights in C++: the local model is sum_i vw(i) M(idx(i)) + sw(i) dM/drho(idx(i)).
%   1-D grids: linear or monotone cubic Hermite; n_rho > 1: multilinear. Outside the grid range:
%   policy 'error' raises, 'clamp' projects onto the range, 'extrapolate' extends the boundary cell
%   (monotone_cubic: boundary value + boundary slope * distance).
  rho = rho(:)';
  if numel(rho) ~= M.nr
    error('snaprom:input', 'interpolation: rho has %d entries, grid has n_rho = %d', numel(rho), M.nr);
  end
  outside = false;
  if M.nr == 1 && M.ng > 1
    ax = M.axes{1};
    r = rho;
    lo = ax(1);
    hi = ax(end);
    if r < lo || r > hi
      outside = true;
      out_of_range(M, 1, r, policy);
      if strcmp(policy, 'clamp')
        r = min(max(r, lo), hi);
      elseif M.cubic
        if r < lo, e = 1; else e = M.ng; end
        idx = e;
        vw = 1;
        sw = r - ax(e);
        return;
      end
    end
    i = min(max(sum(ax <= r), 1), M.ng - 1);
    h = ax(i + 1) - ax(i);
    t = (r - ax(i)) / h;
    idx = [i, i + 1];
    if ~M.cubic
      vw = [1 - t, t];
      sw = [0, 0];
    else
      t2 = t * t;
      t3 = t2 * t;
      vw = [2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2];
      sw = [(t3 - 2 * t2 + t) * h, (t3 - t2) * h];
    end
    return;
  end
  % Multilinear weights on the tensor-product grid (also a 1-point grid).
  d = M.nr;
  lo = zeros(1, d);
  t = zeros(1, d);
  sizes = cellfun(@numel, M.axes);
  for c = 1:d
    ax = M.axes{c};
    r = rho(c);
    if ~isfinite(r)
      error('snaprom:input', 'interpolation: %s is not finite', M.parameter_names{c});
    end
    if r < ax(1) || r > ax(end)
      outside = true;
      out_of_range(M, c, r, policy);
      if strcmp(policy, 'clamp')
        r = min(max(r, ax(1)), ax(end));
      end
    end
    if sizes(c) == 1
      lo(c) = 1;
      t(c) = 0;
      continue;
    end
    i = min(max(sum(ax <= r), 1), sizes(c) - 1);
    lo(c) = i;
    t(c) = (r - ax(i)) / (ax(i + 1) - ax(i));
  end
  idx = [];
  vw = [];
  for m = 0:2^d - 1
    wt = 1;
    skip = false;
    k = 0;
    for c = 1:d
      up = bitand(m, 2^(c - 1)) ~= 0;
      if sizes(c) == 1
        skip = skip || up;
        ic = 1;
      else
        ic = lo(c) + up;
        if up, wt = wt * t(c); else wt = wt * (1 - t(c)); end
      end
      k = k * sizes(c) + (ic - 1);
    end
    if skip || wt == 0, continue; end
    idx(end + 1) = k + 1; %#ok<AGROW>
    vw(end + 1) = wt; %#ok<AGROW>
  end
  if isempty(idx)
    k = 0;
    for c = 1:d
      k = k * sizes(c) + (lo(c) - 1);
    end
    idx = k + 1;
    vw = 1;
  end
  sw = zeros(size(vw));
end

function out_of_range(M, c, r, policy)
  switch policy
    case 'error'
      ax = M.axes{c};
      error('snaprom:outside_grid', 'parameter %s = %.17g outside the grid [%.17g, %.17g] (use clamp or extrapolate)', ...
            M.parameter_names{c}, r, ax(1), ax(end));
    case {'clamp', 'extrapolate'}
    otherwise
      error('snaprom:input', 'out_of_grid = ''%s'', expected error, clamp or extrapolate', policy);
  end
end
