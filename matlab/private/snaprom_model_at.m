function [m, outside] = snaprom_model_at(M, rho, policy)
% SNAPROM_MODEL_AT  The local model at rho, every matrix and trim interpolated entry-wise
%   (LpvInterpolator::evaluate): m.F, m.G, m.L, m.H, m.D, m.P, m.zbar, m.ubar, m.ybar (and m.xbar,
%   m.W when the export holds them).
  [idx, vw, sw, outside] = snaprom_stencil(M, rho, policy);
  have_slopes = ~isempty(fieldnames(M.slope));
  for i = 1:numel(M.members)
    k = M.members{i};
    v = zeros(size(M.value.(k), 1), 1);
    for s = 1:numel(idx)
      if vw(s) ~= 0
        v = v + vw(s) * M.value.(k)(:, idx(s));
      end
      if sw(s) ~= 0
        if ~have_slopes
          error('snaprom:internal', 'slope weight without slopes');
        end
        v = v + sw(s) * M.slope.(k)(:, idx(s));
      end
    end
    m.(k) = reshape(v, M.shape.(k));
  end
end
