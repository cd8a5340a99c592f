function d = snaprom_pchip_slopes(x, Y)
% SNAPROM_PCHIP_SLOPES  Fritsch-Butland / Fritsch-Carlson PCHIP slopes, as libsrc/lpv/interpolation.cc.
%   d = snaprom_pchip_slopes(x, Y): x (n x 1) strictly increasing abscissae, Y (n x m), one column
%   per interpolated entry; d (n x m) the slopes at x. Two points: the secant. Interior slopes are
%   the weighted harmonic mean of the neighbouring secants (0 at local extrema); end slopes are the
%   one-sided three-point estimate with the Fritsch-Carlson limiter (as MATLAB pchip and SciPy
%   PchipInterpolator).
  x = x(:);
  n = numel(x);
  h = diff(x);
  m = bsxfun(@rdivide, diff(Y, 1, 1), h);
  d = zeros(size(Y));
  if n == 2
    d(1, :) = m(1, :);
    d(2, :) = m(1, :);
    return;
  end
  for p = 2:n - 1
    w1 = 2 * h(p) + h(p - 1);
    w2 = h(p) + 2 * h(p - 1);
    a = m(p - 1, :);
    b = m(p, :);
    hm = (w1 + w2) ./ (w1 ./ a + w2 ./ b);
    hm(a .* b <= 0) = 0;
    d(p, :) = hm;
  end
  d(1, :) = edge_slope(h(1), h(2), m(1, :), m(2, :));
  d(n, :) = edge_slope(h(n - 1), h(n - 2), m(n - 1, :), m(n - 2, :));
end

function d = edge_slope(h0, h1, m0, m1)
  d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
  wrong_sign = sign(d) ~= sign(m0);
  limit = ~wrong_sign & sign(m0) ~= sign(m1) & abs(d) > 3 * abs(m0);
  d(limit) = 3 * m0(limit);
  d(wrong_sign) = 0;
end
